# ogskel_formats: point-cloud files (PLY, XYZ/TXT/CSV, PCD, LAS) and skeleton
# files (JSON, PLY, OBJ, SWC). Standard library and Abseil only.
add_library(ogskel_formats
  src/common.cpp
  src/lzf.cpp
  src/ply.cpp
  src/xyz.cpp
  src/pcd.cpp
  src/las.cpp
  src/mesh.cpp
  src/point_cloud_io.cpp
  src/local_frame.cpp
  src/labelled_cloud.cpp
  src/skeleton_json.cpp
  src/skeleton_ply.cpp
  src/skeleton_obj.cpp
  src/skeleton_swc.cpp
  src/skeleton_io.cpp
)
add_library(ogskel::formats ALIAS ogskel_formats)
target_include_directories(ogskel_formats
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:include>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ogskel_formats PUBLIC
  ogskel_core absl::status absl::statusor absl::strings absl::str_format)
# LZF (PCD binary_compressed): liblzf's own sources from Debian's liblzf-dev
# (BSD-2-Clause), compiled in as an object library, so the fuzzers see into
# the decoder and the installed package needs no liblzf.
add_library(ogskel_lzf OBJECT)
target_link_libraries(ogskel_lzf PRIVATE liblzf::embed)
# STRICT_ALIGN: byte loads instead of liblzf's unaligned u16 reads on x86,
# which are undefined behaviour (UBSan stops the fuzzers on them).
target_compile_definitions(ogskel_lzf PRIVATE STRICT_ALIGN=1)
set_target_properties(ogskel_lzf PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_sources(ogskel_formats PRIVATE $<TARGET_OBJECTS:ogskel_lzf>)
target_include_directories(ogskel_formats SYSTEM PRIVATE
  $<TARGET_PROPERTY:liblzf::embed,INTERFACE_INCLUDE_DIRECTORIES>)

# nlohmann/json (header only, MIT) reads and writes the skeleton JSON; only its
# include directory, so the installed package does not depend on it.
target_include_directories(ogskel_formats SYSTEM PRIVATE
  $<TARGET_PROPERTY:nlohmann_json::nlohmann_json,INTERFACE_INCLUDE_DIRECTORIES>)
ogskel_warnings(ogskel_formats)

set_target_properties(ogskel_formats PROPERTIES EXPORT_NAME formats)
install(TARGETS ogskel_formats EXPORT ogskelTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
