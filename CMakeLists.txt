cmake_minimum_required(VERSION 3.25)
project(grugsim VERSION 0.1.0 LANGUAGES CXX)

# Debian's SystemC 2.3.4 is built for C++17; C++20 objects fail to link against it.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRUG_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
option(GRUG_BUILD_TESTS "Build the test suite" ON)
option(GRUG_BUILD_BENCH "Build Google Benchmark targets" ON)

find_package(PkgConfig REQUIRED)
pkg_check_modules(SystemC REQUIRED IMPORTED_TARGET systemc)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)

add_library(grug_warnings INTERFACE)
target_compile_options(grug_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion-null
  $<$<BOOL:${GRUG_WARNINGS_AS_ERRORS}>:-Werror>)

add_subdirectory(workloads)
add_subdirectory(modules)
add_subdirectory(platform)

if(GRUG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()

if(GRUG_BUILD_BENCH)
  find_package(benchmark QUIET)
  find_package(embree 3 QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
