# Unit tests of the CLI's parts (option parser, PNG writer, rasteriser) and
# end-to-end tests running the built `ogskel` binary as a subprocess.
ogskel_test(cli_tests
  SOURCES args_test.cpp png_writer_test.cpp render_test.cpp cli_test.cpp
  LIBS ogskel_cli_lib ZLIB::ZLIB)
add_dependencies(cli_tests ogskel)
