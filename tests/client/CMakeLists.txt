# ogskel_client against in-process servers, the ogskel-server binary and the
# CLI's remote mode; an independent Python client; the installed package.
if(TARGET ogskel_client)
  ogskel_test(client_tests
    SOURCES client_test.cpp security_client_test.cpp
    LIBS ogskel_client ogskel_server_lib ogskel_proto ogskel_synthetic ogskel_core gRPC::grpc++
         Threads::Threads)
  # The subprocess tests run these binaries.
  add_dependencies(client_tests ogskel ogskel-server)
endif()

# An independent client: Python stubs generated at test time, the real
# server binary. Skipped (exit 77) without python3-grpcio/python3-grpc-tools.
if(TARGET ogskel-server AND EXISTS /usr/bin/python3)
  add_test(NAME python_client_test
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.py
            --server-bin $<TARGET_FILE:ogskel-server>
            --proto-root ${CMAKE_SOURCE_DIR}/proto)
  set_tests_properties(python_client_test PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
endif()

# The installed package: `cmake --install` into a temp prefix, client/examples
# built against it with find_package(ogskel), run against the installed server.
# Not in sanitizer builds: the example is built without the sanitizer flags and
# cannot link the instrumented libraries.
if(TARGET ogskel_client AND NOT OGSKEL_SANITIZE AND NOT OGSKEL_TSAN)
  add_test(NAME client_install_test
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})
  set_tests_properties(client_install_test PROPERTIES TIMEOUT 1200 LABELS slow)
endif()
