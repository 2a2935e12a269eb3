# SRMT fleet: distributed actor-learner training of the Shared Recurrent Memory Transformer.
cmake_minimum_required(VERSION 3.25)
project(srmt_fleet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries also go into the Python module (python/), a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(SRMT_SANITIZE "" CACHE STRING "Sanitizers: empty, address (ASan+UBSan) or thread")
option(SRMT_WERROR "Treat warnings as errors" OFF)
option(SRMT_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(SRMT_BUILD_TESTS "Build the tests" ON)
option(SRMT_BUILD_BENCH "Build the benchmarks" ON)

# Data shipped in the repository (data/); tests and benchmarks find it through
# this compile definition, never through the working directory.
set(SRMT_DATA_DIR "${CMAKE_SOURCE_DIR}/data" CACHE PATH "Benchmark maps and scenarios")
get_filename_component(SRMT_DATA_DIR "${SRMT_DATA_DIR}" ABSOLUTE)
# Programs resolve relative data paths of configs (env.map_list, env.benchmark) against
# $SRMT_DATA_DIR at run time, else against this build-time default.
add_compile_definitions(SRMT_DEFAULT_DATA_DIR="${SRMT_DATA_DIR}")

add_library(srmt_warnings INTERFACE)
target_compile_options(srmt_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Woverloaded-virtual -Wno-maybe-uninitialized)
if(SRMT_WERROR)
  target_compile_options(srmt_warnings INTERFACE -Werror)
endif()

if(SRMT_NATIVE)
  # GCC 12.2 with -march=native on AVX-512 machines miscompiles 512-bit SLP vectorisation of
  # plain code (a std::vector<double> initializer {1,1,1,1,1,1,0,0} is stored as eight 1.0s;
  # tests/util/compiler_test.cpp). Preferring 256-bit auto-vectorisation avoids it; Eigen's
  # explicit AVX-512 kernels are unaffected.
  add_compile_options(-march=native -mprefer-vector-width=256)
endif()
if(SRMT_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(SRMT_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(PkgConfig REQUIRED)

# SuiteSparse:GraphBLAS (Debian ships the library and header without a CMake package).
find_path(GRAPHBLAS_INCLUDE_DIR GraphBLAS.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(GRAPHBLAS_LIBRARY graphblas REQUIRED)
add_library(GraphBLAS::GraphBLAS UNKNOWN IMPORTED)
set_target_properties(GraphBLAS::GraphBLAS PROPERTIES
  IMPORTED_LOCATION "${GRAPHBLAS_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${GRAPHBLAS_INCLUDE_DIR}")

if(SRMT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(common)
foreach(dir idl env_server actor learner)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  endif()
endforeach()
option(SRMT_BUILD_PYTHON "Build the Python package srmt_fleet (pybind11)" ON)
if(SRMT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(SRMT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SRMT_BUILD_BENCH AND EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt")
  add_subdirectory(bench)
endif()
