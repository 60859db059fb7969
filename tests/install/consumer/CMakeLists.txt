# A core-only consumer of the installed package: find_package(ogskel
# COMPONENTS core), with gRPC and protobuf made unfindable on purpose.
cmake_minimum_required(VERSION 3.25)
project(ogskel_core_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ogskel REQUIRED COMPONENTS core)
if(TARGET ogskel::client)
  message(FATAL_ERROR "COMPONENTS core loaded the client targets")
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ogskel::core ogskel::formats)
