# ogskel_proto: C++ code generated from skeletonizer.proto (messages and the
# gRPC service); ogskel_proto_convert: the one place that converts between
# those messages and the core's types, and between absl::Status and
# grpc::Status. Both the server and the client link them.

find_program(OGSKEL_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)

# ogskel_grpc_generate(target ROOT dir PROTOS files...): a static library
# `target` holding the protobuf and gRPC C++ code of PROTOS (paths relative to
# ROOT, which is also the import path). Generated headers land in
# ${CMAKE_CURRENT_BINARY_DIR}/gen under their proto path and are included as
# SYSTEM headers, so no warnings come from them.
function(ogskel_grpc_generate target)
  cmake_parse_arguments(ARG "" "ROOT" "PROTOS" ${ARGN})
  set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
  set(srcs)
  foreach(proto ${ARG_PROTOS})
    string(REGEX REPLACE "\\.proto$" "" base ${proto})
    set(out ${gen}/${base}.pb.cc ${gen}/${base}.pb.h ${gen}/${base}.grpc.pb.cc
            ${gen}/${base}.grpc.pb.h)
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
      COMMAND protobuf::protoc
              --proto_path=${ARG_ROOT}
              --cpp_out=${gen}
              --grpc_out=${gen}
              --plugin=protoc-gen-grpc=${OGSKEL_GRPC_CPP_PLUGIN}
              ${ARG_ROOT}/${proto}
      DEPENDS ${ARG_ROOT}/${proto} protobuf::protoc
      COMMENT "protoc ${proto}"
      VERBATIM)
    list(APPEND srcs ${gen}/${base}.pb.cc ${gen}/${base}.grpc.pb.cc)
  endforeach()
  add_library(${target} STATIC ${srcs})
  target_include_directories(${target} SYSTEM PUBLIC $<BUILD_INTERFACE:${gen}>)
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

ogskel_grpc_generate(ogskel_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOS ogskel/v1/skeletonizer.proto)
# The standard gRPC health protocol (Debian's gRPC ships the service, not the
# .proto): the client's health check and the server tests use it.
ogskel_grpc_generate(ogskel_health_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOS grpc/health/v1/health.proto)

# The server reflection protocol: the server serves it behind its token check,
# the tests call it.
ogskel_grpc_generate(ogskel_reflection_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOS grpc/reflection/v1alpha/reflection.proto)

add_library(ogskel_proto_convert STATIC
  ogskel/v1/convert.cpp
  ogskel/v1/status_mapping.cpp)
target_include_directories(ogskel_proto_convert PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(ogskel_proto_convert PUBLIC ogskel_proto ogskel_core ogskel_options
                      absl::status absl::statusor absl::strings absl::str_format)
ogskel_warnings(ogskel_proto_convert)

# Installed (see the top-level ogskelConfig.cmake): the generated headers and
# the .protos beside them, the conversion headers, all under include/.
set_target_properties(ogskel_proto PROPERTIES EXPORT_NAME proto)
set_target_properties(ogskel_health_proto PROPERTIES EXPORT_NAME health_proto)
set_target_properties(ogskel_proto_convert PROPERTIES EXPORT_NAME proto_convert)
foreach(t ogskel_proto ogskel_health_proto ogskel_proto_convert)
  target_include_directories(${t} INTERFACE $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
endforeach()
install(TARGETS ogskel_proto ogskel_health_proto ogskel_proto_convert EXPORT ogskelClientTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gen/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.pb.h")
install(FILES ogskel/v1/skeletonizer.proto ogskel/v1/convert.h ogskel/v1/status_mapping.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ogskel/v1)
