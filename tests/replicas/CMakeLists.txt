# The real ogskel-server binary run as several replicas (failover) and under a
# bounded load (soak), with ogskel::Client; loopback only.
if(TARGET ogskel_client AND TARGET ogskel-server)
  ogskel_test(replica_tests
    SOURCES failover_test.cpp
    LIBS ogskel_client ogskel_synthetic ogskel_core Threads::Threads)
  add_dependencies(replica_tests ogskel-server)

  # Bounded by OGSKEL_SOAK_SECONDS (default 60) plus the drain: far below the
  # 600 s TIMEOUT, also under ASan.
  ogskel_test(soak_tests
    SOURCES soak_test.cpp
    LIBS ogskel_client ogskel_synthetic ogskel_core Threads::Threads
    LABELS slow)
  add_dependencies(soak_tests ogskel-server)
endif()
