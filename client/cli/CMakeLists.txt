# The `ogskel` command-line tool. Everything but main.cpp lives in a static
# library so the tests can reach the option parser, the PNG writer and the
# rasteriser directly; the binary lands in ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}.
add_library(ogskel_cli_lib STATIC
  args.cpp
  common.cpp
  png_writer.cpp
  font.cpp
  render.cpp
  progress.cpp
  remote_args.cpp
  option_flags.cpp
  output_plan.cpp
  huge_page_heap.cpp
  cmd_skeletonize.cpp
  cmd_render.cpp
  cmd_info.cpp
  cmd_generate.cpp
)
target_include_directories(ogskel_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogskel_cli_lib PUBLIC ogskel_core ogskel_formats ogskel_synthetic ogskel_options
                      absl::status absl::statusor absl::strings absl::str_format ZLIB::ZLIB)
target_compile_definitions(ogskel_cli_lib PRIVATE OGSKEL_VERSION="${PROJECT_VERSION}")
ogskel_warnings(ogskel_cli_lib)
if(OGSKEL_BUILD_SERVICE)
  # Remote mode (--server), `ogskel health`, `ogskel server-info`.
  target_sources(ogskel_cli_lib PRIVATE cmd_remote.cpp)
  target_link_libraries(ogskel_cli_lib PUBLIC ogskel_client)
  target_compile_definitions(ogskel_cli_lib PUBLIC OGSKEL_WITH_SERVICE)
endif()

add_executable(ogskel main.cpp)
target_link_libraries(ogskel PRIVATE ogskel_cli_lib)
target_compile_definitions(ogskel PRIVATE OGSKEL_VERSION="${PROJECT_VERSION}")
ogskel_warnings(ogskel)
install(TARGETS ogskel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
