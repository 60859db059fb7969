# Benchmarks. `ogskel_bench` runs one case per process and prints one JSON (or
# TSV) line; bench/run.sh drives it, the CLI and the renderer and writes
# bench/out/results.md. See bench/RESULTS.md.
add_executable(ogskel_bench ogskel_bench.cpp)
target_link_libraries(ogskel_bench PRIVATE ogskel_core ogskel_formats ogskel_synthetic
                      absl::status absl::statusor)
ogskel_warnings(ogskel_bench)

# Success rates of the default pipeline on the synthetic shapes (see RESULTS.md).
add_executable(topology_eval topology_eval.cpp)
target_link_libraries(topology_eval PRIVATE ogskel_core ogskel_options ogskel_synthetic absl::strings)
ogskel_warnings(topology_eval)

# The gRPC service against the in-process core: overhead, upload time,
# allocations, throughput (see RESULTS.md, "Service"). Needs OGSKEL_BUILD_SERVICE.
if(TARGET ogskel_client AND TARGET ogskel_server_lib)
  add_executable(service_bench service_bench.cpp)
  target_link_libraries(service_bench PRIVATE ogskel_client ogskel_server_lib ogskel_core
                        ogskel_formats ogskel_synthetic absl::status absl::statusor Threads::Threads)
  ogskel_warnings(service_bench)
endif()

# File-format operations for before/after timings of the libraries the
# formats use (JSON, LZF; see RESULTS.md, "Libraries").
add_executable(formats_bench formats_bench.cpp)
target_link_libraries(formats_bench PRIVATE ogskel_formats ogskel_core)
ogskel_warnings(formats_bench)
