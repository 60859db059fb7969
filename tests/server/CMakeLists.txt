# End-to-end tests of the gRPC service: an in-process server on port 0 and the
# raw generated stub; metrics_test.cpp scrapes its /metrics endpoint.
if(TARGET ogskel_server_lib)
  ogskel_test(server_tests
    SOURCES server_test.cpp metrics_test.cpp
    LIBS ogskel_server_lib ogskel_proto_convert ogskel_proto ogskel_health_proto
         ogskel_synthetic ogskel_core gRPC::grpc++ Threads::Threads)
endif()
