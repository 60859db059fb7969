# The `ogskel` command-line tool. Everything but main.cpp lives in static
# libraries so the tests can reach the option parser, the PNG writer and the
# rasteriser directly; the binaries land in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}.
#
# With the service (OGSKEL_BUILD_SERVICE), two binaries are built from the same
# sources (remote_exec.h says why):
#   ogskel         without the gRPC client; `skeletonize --server`, `health`
#                  and `server-info` exec ogskel-remote from its own directory;
#   ogskel-remote  the same tool with the client linked in.

# The commands and parts that do not depend on the client.
add_library(ogskel_cli_base STATIC
  args.cpp
  common.cpp
  png_writer.cpp
  font.cpp
  render.cpp
  progress.cpp
  option_flags.cpp
  output_plan.cpp
  huge_page_heap.cpp
  remote_help.cpp
  cmd_render.cpp
  cmd_info.cpp
  cmd_generate.cpp
)
target_include_directories(ogskel_cli_base PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogskel_cli_base PUBLIC ogskel_core ogskel_formats ogskel_synthetic ogskel_options
                      absl::status absl::statusor absl::strings absl::str_format ZLIB::ZLIB)
ogskel_warnings(ogskel_cli_base)

# The files that differ with the client: compiled once per binary.
set(OGSKEL_CLI_CLIENT_SOURCES cmd_skeletonize.cpp remote_args.cpp)

# The whole tool as the tests link it: with the client when there is one.
add_library(ogskel_cli_lib STATIC ${OGSKEL_CLI_CLIENT_SOURCES})
target_link_libraries(ogskel_cli_lib PUBLIC ogskel_cli_base)
ogskel_warnings(ogskel_cli_lib)
if(OGSKEL_BUILD_SERVICE)
  # Remote mode (--server), `ogskel health`, `ogskel server-info`.
  target_sources(ogskel_cli_lib PRIVATE cmd_remote.cpp)
  target_link_libraries(ogskel_cli_lib PUBLIC ogskel_client)
  target_compile_definitions(ogskel_cli_lib PUBLIC OGSKEL_WITH_SERVICE)

  add_library(ogskel_cli_local STATIC ${OGSKEL_CLI_CLIENT_SOURCES} remote_exec.cpp)
  target_link_libraries(ogskel_cli_local PUBLIC ogskel_cli_base)
  target_compile_definitions(ogskel_cli_local PUBLIC OGSKEL_REMOTE_BY_EXEC)
  ogskel_warnings(ogskel_cli_local)

  add_executable(ogskel-remote main.cpp)
  target_link_libraries(ogskel-remote PRIVATE ogskel_cli_lib)
  target_compile_definitions(ogskel-remote PRIVATE OGSKEL_VERSION="${PROJECT_VERSION}")
  ogskel_warnings(ogskel-remote)
  install(TARGETS ogskel-remote RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

add_executable(ogskel main.cpp)
if(OGSKEL_BUILD_SERVICE)
  target_link_libraries(ogskel PRIVATE ogskel_cli_local)
  # ogskel runs the remote commands through it.
  add_dependencies(ogskel ogskel-remote)
else()
  target_link_libraries(ogskel PRIVATE ogskel_cli_lib)
endif()
target_compile_definitions(ogskel PRIVATE OGSKEL_VERSION="${PROJECT_VERSION}")
ogskel_warnings(ogskel)
install(TARGETS ogskel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
