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
