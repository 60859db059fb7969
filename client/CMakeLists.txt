# Everything outside the core that a user touches: file formats, synthetic
# scans, the `ogskel` CLI (and, with the service, the gRPC client library).
add_subdirectory(options)
add_subdirectory(formats)
add_subdirectory(synthetic)
if(OGSKEL_BUILD_SERVICE)
  add_subdirectory(lib)
endif()
add_subdirectory(cli)
