ogskel_test(formats_tests
  SOURCES
    ply_test.cpp
    skeleton_test.cpp
    xyz_pcd_test.cpp
    las_test.cpp
    local_frame_test.cpp
    file_io_test.cpp
    swc_rules_test.cpp
    mesh_test.cpp
  LIBS ogskel_formats ogskel_synthetic ogskel_core)
