# End-to-end tests of the gRPC service: an in-process server on port 0 and the
# raw generated stub.
if(TARGET ogskel_server_lib)
  ogskel_grpc_generate(ogskel_test_health_proto
    ROOT ${CMAKE_CURRENT_SOURCE_DIR}/proto
    PROTOS grpc/health/v1/health.proto)
  ogskel_test(server_tests
    SOURCES server_test.cpp
    LIBS ogskel_server_lib ogskel_proto_convert ogskel_proto ogskel_test_health_proto
         ogskel_synthetic ogskel_core gRPC::grpc++ Threads::Threads)
endif()
