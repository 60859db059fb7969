cmake_minimum_required(VERSION 3.25)
project(ogskel VERSION 0.1.0 LANGUAGES C CXX
  DESCRIPTION "Curve skeletons of point clouds (Octree-graph), Apache-2.0")

# ogskel: Octree-graph curve skeletons of point clouds (Cao & Xu, CENet 2015).
# Layers, one target each: ogskel_core (geometry, no I/O), ogskel_formats and
# ogskel_synthetic (files and generated scans), the `ogskel` CLI; the gRPC service
# (proto/, server/) builds on the same core.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OGSKEL_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OGSKEL_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(OGSKEL_BUILD_SERVICE "Build the gRPC service and client (needs gRPC, Protobuf)" ON)
option(OGSKEL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(OGSKEL_TSAN "Build with ThreadSanitizer" OFF)
option(OGSKEL_WERROR "Treat warnings as errors" OFF)
option(OGSKEL_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang only)" OFF)
option(OGSKEL_BUILD_PYTHON "Build the Python package's extension (python/, needs pybind11-dev)" ON)

# BUILD_SHARED_LIBS=ON builds ogskel_core, _formats, _options and _synthetic
# as shared libraries (the gRPC client stays static); installed programs find
# them through their RPATH.
option(BUILD_SHARED_LIBS "Build the core libraries as shared libraries" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(OGSKEL_CCACHE ccache)
if(OGSKEL_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${OGSKEL_CCACHE})
endif()

if(OGSKEL_SANITIZE AND OGSKEL_TSAN)
  message(FATAL_ERROR "OGSKEL_SANITIZE and OGSKEL_TSAN cannot be combined")
endif()
if(OGSKEL_FUZZ AND (OGSKEL_SANITIZE OR OGSKEL_TSAN))
  message(FATAL_ERROR "OGSKEL_FUZZ already builds with ASan + UBSan: use a separate build "
                      "directory without OGSKEL_SANITIZE / OGSKEL_TSAN")
endif()
if(OGSKEL_FUZZ)
  if(NOT OGSKEL_BUILD_TESTS)
    message(FATAL_ERROR "OGSKEL_FUZZ needs OGSKEL_BUILD_TESTS=ON (the fuzzers live in tests/fuzz)")
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OGSKEL_FUZZ needs clang with libFuzzer (found ${CMAKE_CXX_COMPILER_ID}): "
                        "install it with `scripts/quickstart.sh setup` (packages clang, "
                        "libclang-rt-14-dev) and configure a fresh build directory with "
                        "CC=clang CXX=clang++")
  endif()
  # Every library gets coverage instrumentation and the sanitizers, so the
  # fuzzers see into the parsers; only the harnesses link libFuzzer's main
  # (-fsanitize=fuzzer, tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OGSKEL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OGSKEL_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

include(cmake/warnings.cmake)
include(GNUInstallDirs)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

find_package(absl REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)  # the skeleton JSON (client/formats)
find_package(liblzf 3.6 REQUIRED)          # PCD binary_compressed (client/formats)

if(OGSKEL_BUILD_SERVICE)
  # The service layers (next milestone) use these; finding them now keeps the
  # set-up script and the build honest about what a full build needs.
  find_package(Protobuf REQUIRED)
  find_package(gRPC CONFIG REQUIRED)
  find_package(spdlog REQUIRED)
  add_subdirectory(proto)
  add_subdirectory(server)
endif()

add_subdirectory(core)
add_subdirectory(client)
# The Python extension loads into an uninstrumented python3: not in the
# sanitizer or fuzzing builds.
if(OGSKEL_BUILD_PYTHON AND NOT OGSKEL_SANITIZE AND NOT OGSKEL_TSAN AND NOT OGSKEL_FUZZ)
  add_subdirectory(python)
endif()

# Installed package. `find_package(ogskel COMPONENTS core)` gives ogskel::core,
# ogskel::formats, ogskel::options and ogskel::synthetic (Abseil only, no gRPC
# or protobuf needed: ogskelTargets); the `client` component (the default with
# the service) adds ogskel::client and the proto libraries it links
# (ogskelClientTargets). Also a pkg-config file, ogskel.pc, for the core part.
include(CMakePackageConfigHelpers)
set(OGSKEL_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/ogskel)
install(EXPORT ogskelTargets NAMESPACE ogskel:: DESTINATION ${OGSKEL_CMAKE_DIR})
if(OGSKEL_BUILD_SERVICE)
  install(EXPORT ogskelClientTargets NAMESPACE ogskel:: DESTINATION ${OGSKEL_CMAKE_DIR})
endif()
file(RELATIVE_PATH OGSKEL_PC_UP "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/ogskel.pc.in ${CMAKE_CURRENT_BINARY_DIR}/ogskel.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ogskel.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/ogskel)
configure_package_config_file(cmake/ogskelConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/ogskelConfig.cmake INSTALL_DESTINATION ${OGSKEL_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ogskelConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ogskelConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/ogskelConfigVersion.cmake
        DESTINATION ${OGSKEL_CMAKE_DIR})

if(OGSKEL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OGSKEL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
