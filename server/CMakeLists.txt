# ogskel_server_lib: the ogskel.v1.Skeletonizer service (gRPC callback API),
# its worker pool, limits, logging, Prometheus metrics and server reflection
# (its own, behind the token: not gRPC's plugin); `ogskel-server`: a
# thin main() over it. OpenSSL (the library gRPC itself uses on Debian) parses
# the TLS files up front and hashes bearer tokens.
find_package(OpenSSL REQUIRED)
add_library(ogskel_server_lib STATIC
  src/auth.cpp
  src/worker_pool.cpp
  src/job_limits.cpp
  src/job.cpp
  src/log_limiter.cpp
  src/listen_address.cpp
  src/logging.cpp
  src/metrics.cpp
  src/peer_uploads.cpp
  src/reflection.cpp
  src/service.cpp
  src/server.cpp
  src/upload_watchdog.cpp
)
find_package(prometheus-cpp CONFIG REQUIRED)
target_include_directories(ogskel_server_lib
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ogskel_server_lib
  PUBLIC ogskel_core absl::status absl::statusor
  PRIVATE ogskel_proto_convert ogskel_proto ogskel_health_proto ogskel_reflection_proto gRPC::grpc++
          prometheus-cpp::core prometheus-cpp::pull
          spdlog::spdlog absl::strings absl::str_format OpenSSL::Crypto Threads::Threads)
target_compile_definitions(ogskel_server_lib PRIVATE OGSKEL_VERSION="${PROJECT_VERSION}")
ogskel_warnings(ogskel_server_lib)

add_executable(ogskel-server main.cpp)
target_link_libraries(ogskel-server PRIVATE ogskel_server_lib
  absl::flags absl::flags_parse absl::flags_usage absl::flags_reflection absl::strings)
ogskel_warnings(ogskel-server)
install(TARGETS ogskel-server RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
