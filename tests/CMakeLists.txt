find_package(GTest REQUIRED)
include(GoogleTest)

# ogskel_test(name sources... LIBS libs... [LABELS labels...]): one gtest
# executable, registered test by test with ctest (with the labels, e.g.
# slow). Tests that read ../shared/data get its path in OGSKEL_SHARED_DATA
# and skip cleanly when it is absent.
set(OGSKEL_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of real scans for the optional tests")
function(ogskel_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    OGSKEL_SHARED_DATA="${OGSKEL_SHARED_DATA}"
    OGSKEL_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}"
    OGSKEL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  ogskel_warnings(${name})
  set(labels)
  if(ARG_LABELS)
    set(labels LABELS "${ARG_LABELS}")
  endif()
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 ${labels})
endfunction()

foreach(dir core options formats synthetic cli server client replicas deploy fuzz python install readme)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
