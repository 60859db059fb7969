# Benchmarks. `ogskel_bench` runs one case per process and prints one JSON (or
# TSV) line; bench/run.sh drives it, the CLI and the renderer and writes
# bench/out/results.md. See bench/RESULTS.md.
add_executable(ogskel_bench ogskel_bench.cpp)
target_link_libraries(ogskel_bench PRIVATE ogskel_core ogskel_formats ogskel_synthetic
                      absl::status absl::statusor)
ogskel_warnings(ogskel_bench)

# Success rates of the default pipeline on the synthetic shapes (see RESULTS.md).
add_executable(topology_eval topology_eval.cpp)
target_link_libraries(topology_eval PRIVATE ogskel_core ogskel_synthetic)
ogskel_warnings(topology_eval)
