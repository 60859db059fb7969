# ogskel_options (ogskel::options): the table of every SkeletonizeOptions
# field (name, type, doc) that the CLI, the wire conversion and the Python
# package set options by. Core and Abseil only (no protobuf): the CLI and the
# Python module use it without the service.
add_library(ogskel_options src/option_table.cpp)
add_library(ogskel::options ALIAS ogskel_options)
target_include_directories(ogskel_options PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ogskel_options PUBLIC ogskel_core absl::status absl::strings)
set_target_properties(ogskel_options PROPERTIES EXPORT_NAME options POSITION_INDEPENDENT_CODE ON)
ogskel_warnings(ogskel_options)

install(TARGETS ogskel_options EXPORT ogskelTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
