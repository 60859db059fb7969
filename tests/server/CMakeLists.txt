# End-to-end tests of the gRPC service: an in-process server on port 0 and the
# raw generated stubs (service_fixture.h); metrics_test.cpp and codes_test.cpp
# scrape its /metrics endpoint. security_test.cpp and logging_test.cpp also
# unit-test the token check and the log's rate limit, so they see the
# server's private headers (server/src).
if(TARGET ogskel_server_lib)
  ogskel_test(server_tests
    SOURCES server_test.cpp upload_limits_test.cpp codes_test.cpp connection_test.cpp
            metrics_test.cpp security_test.cpp logging_test.cpp
    LIBS ogskel_server_lib ogskel_proto_convert ogskel_proto ogskel_health_proto
         ogskel_reflection_proto
         ogskel_synthetic ogskel_core gRPC::grpc++ Threads::Threads)
  target_include_directories(server_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
endif()
