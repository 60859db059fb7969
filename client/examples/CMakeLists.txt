# A standalone project using the installed ogskel package:
#   cmake -S client/examples -B build-example -DCMAKE_PREFIX_PATH=/path/to/prefix
#   cmake --build build-example && build-example/ogskel_example localhost:50051
cmake_minimum_required(VERSION 3.25)
project(ogskel_example LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(ogskel REQUIRED)

add_executable(ogskel_example main.cpp)
target_link_libraries(ogskel_example PRIVATE ogskel::client)
