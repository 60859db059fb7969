ogskel_test(core_tests
  SOURCES point_cloud_test.cpp
  LIBS ogskel_core)
