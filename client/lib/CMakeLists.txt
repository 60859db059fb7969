# ogskel_client (ogskel::client): the C++ client of the gRPC service. Its
# header has no gRPC types; proto <-> core conversion is ogskel_proto_convert.
add_library(ogskel_client STATIC
  src/client.cpp
  src/call.cpp
  src/cancel_token.cpp
  src/credentials.cpp)
add_library(ogskel::client ALIAS ogskel_client)
target_include_directories(ogskel_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ogskel_client
  PUBLIC ogskel_core absl::status absl::statusor
  PRIVATE ogskel_proto_convert ogskel_proto ogskel_health_proto gRPC::grpc++ absl::strings
          Threads::Threads)
set_target_properties(ogskel_client PROPERTIES EXPORT_NAME client POSITION_INDEPENDENT_CODE ON)
ogskel_warnings(ogskel_client)

install(TARGETS ogskel_client EXPORT ogskelClientTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
