# core_tests: unit and property tests of ogskel_core, one file per concept.
# topology_test.cpp (end-to-end topology) is written separately and joins the
# binary when present.
set(OGSKEL_CORE_TEST_SOURCES
  point_cloud_test.cpp
  octree_test.cpp
  octree_graph_test.cpp
  reduction_test.cpp
  working_points_test.cpp
  geometry_test.cpp
  point_grid_test.cpp
  kd_tree_test.cpp
  indexed_heap_test.cpp
  neighbor_graph_test.cpp
  reeb_graph_test.cpp
  reeb_cleanup_test.cpp
  skeleton_spurs_test.cpp
  embedding_test.cpp
  winding_test.cpp
  skeletonize_api_test.cpp
  issue8_cases_test.cpp)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/topology_test.cpp)
  list(APPEND OGSKEL_CORE_TEST_SOURCES topology_test.cpp)
endif()
ogskel_test(core_tests
  SOURCES ${OGSKEL_CORE_TEST_SOURCES}
  LIBS ogskel_core ogskel_synthetic)
# winding_test.cpp, geometry_test.cpp, point_grid_test.cpp, kd_tree_test.cpp
# and indexed_heap_test.cpp test private helpers of the core (core/src/winding.h,
# geometry.h, point_grid.h, kd_tree.h, indexed_heap.h).
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
