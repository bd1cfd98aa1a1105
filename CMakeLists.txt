cmake_minimum_required(VERSION 3.22)
# C is enabled because Debian's VTK config needs MPI::MPI_C (see shared/notes/offscreen-rendering.md).
project(radiomap VERSION 0.1.0 DESCRIPTION "LiDAR + Wi-Fi map authoring, rendering and relocalization checks"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(RADIOMAP_BUILD_TESTS "Build the unit and integration tests" ON)
option(RADIOMAP_BUILD_BENCHMARKS "Build the Google Benchmark executables" ON)
option(RADIOMAP_BUILD_EXAMPLES "Build the example programs" ON)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "radiomap: build out of the source tree (cmake -S . -B build)")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RadiomapWarnings)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)       # SHA-256 of store layers (libcrypto)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(PCL 1.12 REQUIRED COMPONENTS common io kdtree search filters registration)
find_package(octomap REQUIRED)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/radiomap/version.hpp @ONLY)

add_subdirectory(src)
add_subdirectory(maps)
add_subdirectory(render)
add_subdirectory(tools)

if(RADIOMAP_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(RADIOMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RADIOMAP_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
