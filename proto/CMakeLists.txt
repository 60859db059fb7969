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
  target_include_directories(${target} SYSTEM PUBLIC ${gen})
  target_link_libraries(${target} PUBLIC protobuf::libprotobuf gRPC::grpc++)
  set_target_properties(${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

ogskel_grpc_generate(ogskel_proto
  ROOT ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOS ogskel/v1/skeletonizer.proto)

add_library(ogskel_proto_convert STATIC
  ogskel/v1/convert.cpp
  ogskel/v1/status_mapping.cpp)
target_include_directories(ogskel_proto_convert PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ogskel_proto_convert PUBLIC ogskel_proto ogskel_core
                      absl::status absl::statusor absl::strings absl::str_format)
ogskel_warnings(ogskel_proto_convert)
