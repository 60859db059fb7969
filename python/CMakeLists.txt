# _ogskel, the C++ extension of the `ogskel` Python package (pybind11 from
# Debian's pybind11-dev), and, for the in-tree tests, the package assembled
# in ${OGSKEL_PYTHON_OUTPUT_DIR}: the Python sources, the extension and the
# gRPC stubs generated from skeletonizer.proto. `pip install ./python`
# (python/setup.py) builds the same target into its own build directory.
# Debian's python3 (its numpy, grpcio and pytest), not another one first on PATH.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

set(OGSKEL_PYTHON_OUTPUT_DIR ${CMAKE_BINARY_DIR}/python/ogskel CACHE PATH
    "Where the _ogskel extension (and, in the build tree, the package) goes")

# NO_EXTRAS: no LTO or stripping, which only slow the build down here.
pybind11_add_module(_ogskel NO_EXTRAS src/module.cpp)
target_link_libraries(_ogskel PRIVATE ogskel_core ogskel_formats ogskel_options)
set_target_properties(_ogskel PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${OGSKEL_PYTHON_OUTPUT_DIR})
ogskel_warnings(_ogskel)
# Position-independent static libraries for a shared module.
foreach(t ogskel_core ogskel_formats ogskel_options)
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()

# In the build tree: the package next to the extension, with its stubs.
if(NOT OGSKEL_PYTHON_EXTENSION_ONLY)
  file(GLOB OGSKEL_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ogskel/*.py)
  set(stamp ${CMAKE_CURRENT_BINARY_DIR}/package.stamp)
  add_custom_command(
    OUTPUT ${stamp}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${OGSKEL_PYTHON_OUTPUT_DIR}
    COMMAND ${CMAKE_COMMAND} -E copy ${OGSKEL_PYTHON_SOURCES} ${OGSKEL_PYTHON_OUTPUT_DIR}
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_stubs.py
            ${PROJECT_SOURCE_DIR}/proto ${OGSKEL_PYTHON_OUTPUT_DIR}/..
    COMMAND ${CMAKE_COMMAND} -E touch ${stamp}
    DEPENDS ${OGSKEL_PYTHON_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/gen_stubs.py
            ${PROJECT_SOURCE_DIR}/proto/ogskel/v1/skeletonizer.proto
    COMMENT "python package in ${OGSKEL_PYTHON_OUTPUT_DIR}"
    VERBATIM)
  add_custom_target(ogskel_python ALL DEPENDS ${stamp} _ogskel)
endif()
