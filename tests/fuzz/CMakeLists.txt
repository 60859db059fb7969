# libFuzzer harnesses for every parser of untrusted bytes (see README.md).
# Built only with -DOGSKEL_FUZZ=ON (clang; the top-level CMakeLists.txt checks
# the compiler and instruments every library). Each fuzzer is also a short
# ctest run over its seed corpus, labelled `fuzz`.
if(NOT OGSKEL_FUZZ)
  return()
endif()

if(NOT TARGET ogskel_proto_convert)
  message(FATAL_ERROR "OGSKEL_FUZZ needs OGSKEL_BUILD_SERVICE=ON (the wire-protocol fuzzers and "
                      "the seed generator use the generated protobuf code)")
endif()

# clang without its runtime package links -fsanitize=fuzzer with an obscure
# "cannot find libclang_rt.fuzzer" error; say what to install instead.
include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer,address,undefined)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer,address,undefined)
check_cxx_source_compiles([=[
#include <cstddef>
#include <cstdint>
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }
]=] OGSKEL_HAVE_LIBFUZZER)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)
if(NOT OGSKEL_HAVE_LIBFUZZER)
  message(FATAL_ERROR "OGSKEL_FUZZ: ${CMAKE_CXX_COMPILER} cannot link a libFuzzer binary "
                      "(-fsanitize=fuzzer,address,undefined); install clang's runtime with "
                      "`scripts/quickstart.sh setup` (package libclang-rt-14-dev)")
endif()

set(OGSKEL_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs as a ctest test")
# A fixed seed makes the short ctest runs replayable (the same seed, binary
# and corpus give the same inputs, up to timing), so an unrelated change does
# not turn them red with a new random find; campaign.sh explores with random
# seeds. 0: a random seed every run.
set(OGSKEL_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the ctest runs (0: random)")
set(seeds_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(corpus_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set(artifacts_dir ${CMAKE_CURRENT_BINARY_DIR}/artifacts)
file(MAKE_DIRECTORY ${artifacts_dir})

# The seed corpora: tests/fuzz/seeds/<fuzzer>/ (hand-written edge cases)
# copied next to what make_seeds writes with the project's own writers. Both
# land in the build directory; the source tree is never written.
add_executable(ogskel_make_seeds make_seeds.cpp)
target_link_libraries(ogskel_make_seeds PRIVATE ogskel_formats ogskel_synthetic ogskel_core
                      ogskel_proto_convert ogskel_proto)
ogskel_warnings(ogskel_make_seeds)
file(GLOB_RECURSE hand_seeds CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/seeds/*)
add_custom_command(
  OUTPUT ${seeds_dir}/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${seeds_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/seeds ${seeds_dir}
  COMMAND ogskel_make_seeds ${seeds_dir}
  COMMAND ${CMAKE_COMMAND} -E touch ${seeds_dir}/.stamp
  DEPENDS ogskel_make_seeds ${hand_seeds}
  COMMENT "fuzz seed corpora"
  VERBATIM)
add_custom_target(ogskel_fuzz_seeds ALL DEPENDS ${seeds_dir}/.stamp)
# `cmake --build B --target ogskel_fuzzers`: every fuzzer and the seeds.
add_custom_target(ogskel_fuzzers ALL DEPENDS ogskel_fuzz_seeds)

# ogskel_fuzzer(name SOURCES ... LIBS ... [DEFINES ...] [DICT file]): a
# libFuzzer binary bin/<name> and its ctest run: OGSKEL_FUZZ_SECONDS over a
# corpus in the build directory (first directory: libFuzzer adds what it
# finds there) plus the seeds. Any crash, leak, timeout or sanitizer report
# fails the test; the input is kept in artifacts/.
function(ogskel_fuzzer name)
  cmake_parse_arguments(ARG "" "DICT" "SOURCES;LIBS;DEFINES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  ogskel_warnings(${name})
  add_dependencies(ogskel_fuzzers ${name})
  file(MAKE_DIRECTORY ${corpus_dir}/${name})
  file(MAKE_DIRECTORY ${seeds_dir}/${name})
  set(dict)
  if(ARG_DICT)
    set(dict -dict=${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DICT})
  endif()
  add_test(NAME fuzz.${name}
    COMMAND ${name} -max_total_time=${OGSKEL_FUZZ_SECONDS} -seed=${OGSKEL_FUZZ_SEED} -timeout=10 -rss_limit_mb=2048
            -max_len=65536 -error_exitcode=77 -timeout_exitcode=78
            -artifact_prefix=${artifacts_dir}/${name}- -print_final_stats=1 ${dict}
            ${corpus_dir}/${name} ${seeds_dir}/${name})
  set_tests_properties(fuzz.${name} PROPERTIES
    LABELS fuzz
    TIMEOUT 300
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1;LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
endfunction()

set(cloud_libs ogskel_formats ogskel_core)
foreach(format ply xyz pcd las obj stl off)
  string(TOUPPER ${format} upper)
  string(SUBSTRING ${upper} 0 1 first)
  string(SUBSTRING ${format} 1 -1 rest)
  ogskel_fuzzer(${format}_fuzzer SOURCES cloud_fuzzer.cpp LIBS ${cloud_libs}
    DEFINES OGSKEL_FUZZ_CLOUD_FORMAT=k${first}${rest} DICT dict/${format}.dict)
endforeach()
ogskel_fuzzer(cloud_auto_fuzzer SOURCES cloud_fuzzer.cpp LIBS ${cloud_libs}
  DEFINES OGSKEL_FUZZ_CLOUD_FORMAT=kAuto DICT dict/cloud.dict)
ogskel_fuzzer(lzf_fuzzer SOURCES lzf_fuzzer.cpp LIBS ogskel_formats)

foreach(format json ply obj swc)
  string(TOUPPER ${format} upper)
  string(SUBSTRING ${upper} 0 1 first)
  string(SUBSTRING ${format} 1 -1 rest)
  ogskel_fuzzer(skeleton_${format}_fuzzer SOURCES skeleton_fuzzer.cpp LIBS ogskel_formats ogskel_core
    DEFINES OGSKEL_FUZZ_SKELETON_FORMAT=k${first}${rest} DICT dict/skeleton_${format}.dict)
endforeach()

# job.cpp, worker_pool.cpp and job_limits.cpp are compiled in directly: the server library
# around them (gRPC reactors, metrics) plays no part in the validation.
ogskel_fuzzer(job_fuzzer
  SOURCES job_fuzzer.cpp ${PROJECT_SOURCE_DIR}/server/src/job.cpp
          ${PROJECT_SOURCE_DIR}/server/src/worker_pool.cpp
          ${PROJECT_SOURCE_DIR}/server/src/job_limits.cpp
  LIBS ogskel_proto_convert ogskel_proto ogskel_core absl::str_format Threads::Threads)
target_include_directories(job_fuzzer PRIVATE ${PROJECT_SOURCE_DIR}/server/src
                                              ${PROJECT_SOURCE_DIR}/server/include)
ogskel_fuzzer(response_fuzzer SOURCES response_fuzzer.cpp LIBS ogskel_proto_convert ogskel_proto)
