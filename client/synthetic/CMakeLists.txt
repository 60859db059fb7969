# ogskel_synthetic: synthetic scans of tube-like shapes with known skeletons
# (for the demo, the tests and the benchmarks). Standard library + Abseil status.
add_library(ogskel_synthetic
  src/shapes.cpp
)
add_library(ogskel::synthetic ALIAS ogskel_synthetic)
target_include_directories(ogskel_synthetic PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(ogskel_synthetic PUBLIC absl::status absl::statusor absl::strings)
ogskel_warnings(ogskel_synthetic)

set_target_properties(ogskel_synthetic PROPERTIES EXPORT_NAME synthetic)
install(TARGETS ogskel_synthetic EXPORT ogskelTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
