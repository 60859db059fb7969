# Unit tests of the CLI's parts (option parser, PNG writer, rasteriser) and
# end-to-end tests running the built `ogskel` binary as a subprocess.
ogskel_test(cli_tests
  SOURCES args_test.cpp huge_page_heap_test.cpp png_writer_test.cpp render_test.cpp cli_test.cpp skeletonize_test.cpp
  LIBS ogskel_cli_lib ZLIB::ZLIB)
if(TARGET ogskel_server_lib)
  # The CLI against a real ogskel-server, and the default limit it shares.
  target_sources(cli_tests PRIVATE remote_test.cpp remote_exec_test.cpp)
  target_link_libraries(cli_tests PRIVATE ogskel_server_lib ogskel_client)
  add_dependencies(cli_tests ogskel-server)
endif()
add_dependencies(cli_tests ogskel)
