cmake_minimum_required(VERSION 3.25)
project(rigsense VERSION 0.1.0 DESCRIPTION "Perception kernels for rooms watched by several sensors" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(RIGSENSE_BUILD_TESTS "Build the GoogleTest and pytest suites" ON)
option(RIGSENSE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(RIGSENSE_BUILD_PYTHON "Build the pybind11 module rigsense._core" ON)
option(RIGSENSE_BUILD_APPS "Build the command-line tools and the rig runner" ON)
set(RIGSENSE_SANITIZE "" CACHE STRING "Sanitizers for every target: '', 'address;undefined' or 'thread'")
set(RIGSENSE_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real data for tests and evaluations (overridable at run time by RIGSENSE_DATA)")
set(RIGSENSE_REFERENCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/reference" CACHE PATH
    "Reference oracles (overridable at run time by RIGSENSE_REFERENCE)")
set(RIGSENSE_PYTHON "/usr/bin/python3" CACHE FILEPATH "The Python that sees Debian's python3-* packages")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(RigsenseCompilerCache)
include(RigsenseSanitizers)
include(RigsenseDependencies)

# --- the header library -------------------------------------------------------------------------
add_library(rigsense INTERFACE)
add_library(rigsense::rigsense ALIAS rigsense)
target_include_directories(rigsense INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rigsense INTERFACE cxx_std_17)
target_link_libraries(rigsense INTERFACE Eigen3::Eigen ${RIGSENSE_OPENCV_LIBS})

# --- the compiled parts, one library per module (cmake/RigsenseModules.cmake) ---------------
include(RigsenseModules)

if(RIGSENSE_BUILD_APPS)
  add_subdirectory(src/apps)
endif()
set(RIGSENSE_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python")
if(RIGSENSE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(RIGSENSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RIGSENSE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

include(RigsenseInstall)
