ogskel_test(formats_tests
  SOURCES
    ply_test.cpp
    skeleton_test.cpp
    xyz_pcd_test.cpp
    las_test.cpp
  LIBS ogskel_formats)
