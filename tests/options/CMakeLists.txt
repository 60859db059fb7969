# The option table against SkeletonizeOptions (and, with the service, the
# JobOptions message and its conversion).
set(options_test_libs ogskel_options ogskel_core)
if(TARGET ogskel_proto_convert)
  list(APPEND options_test_libs ogskel_proto_convert)
endif()
ogskel_test(options_tests SOURCES options_test.cpp LIBS ${options_test_libs})
if(TARGET ogskel_proto_convert)
  target_compile_definitions(options_tests PRIVATE OGSKEL_TEST_PROTO)
endif()
