# The installed package for core-only consumers (no gRPC), pkg-config and
# BUILD_SHARED_LIBS. Not in sanitizer builds (the consumer is built without
# their flags).
if(NOT OGSKEL_SANITIZE AND NOT OGSKEL_TSAN AND NOT OGSKEL_FUZZ)
  add_test(NAME core_install_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(core_install_test PROPERTIES TIMEOUT 1500 LABELS slow)
endif()
