# ogskel_core: the Octree-graph skeletonizer. Standard library and Abseil's
# status types only: no gRPC, protobuf, files or logging.
add_library(ogskel_core
  src/point_cloud.cpp
  src/run_control.cpp
  src/skeleton.cpp
  src/octree.cpp
  src/octree_graph.cpp
  src/reduction.cpp
  src/working_points.cpp
  src/kd_tree.cpp
  src/point_grid.cpp
  src/neighbor_graph.cpp
  src/reeb_graph.cpp
  src/sample_geometry.cpp
  src/inward_normals.cpp
  src/reeb_cleanup.cpp
  src/embedding.cpp
  src/skeleton_spurs.cpp
  src/geometry.cpp
  src/skeletonize.cpp
)
add_library(ogskel::core ALIAS ogskel_core)
target_include_directories(ogskel_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(ogskel_core PUBLIC absl::status absl::statusor)
ogskel_warnings(ogskel_core)

set_target_properties(ogskel_core PROPERTIES EXPORT_NAME core)
install(TARGETS ogskel_core EXPORT ogskelTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
