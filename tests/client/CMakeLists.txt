# ogskel_client against in-process servers, the ogskel-server binary and the
# CLI's remote mode; an independent Python client; the installed package.
if(TARGET ogskel_client)
  ogskel_test(client_tests
    SOURCES client_test.cpp
    LIBS ogskel_client ogskel_server_lib ogskel_synthetic ogskel_core Threads::Threads)
  # The subprocess tests run these binaries.
  add_dependencies(client_tests ogskel ogskel-server)
endif()
