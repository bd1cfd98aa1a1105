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
option(RADIOMAP_FUZZ "Build the libFuzzer targets of fuzz/ (Clang; see scripts/fuzz.py)" OFF)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "radiomap: build out of the source tree (cmake -S . -B build)")
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RadiomapWarnings)
include(RadiomapSharedData)   # RADIOMAP_SHARED_DIR: the public test data
include(RadiomapSanitize)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenSSL REQUIRED)       # SHA-256 of store layers (libcrypto)
find_package(CLI11 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs dnn)
find_package(PCL 1.12 REQUIRED COMPONENTS common io kdtree search filters registration)
find_package(octomap REQUIRED)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/radiomap/version.hpp @ONLY)

# The libraries, floor by floor (docs/architecture.md). A library links and includes only libraries on lower
# floors; tests/architecture checks it on every test run.
#   0 core                        types, errors, LiDAR model, PCL-free readers and writers
#   1 descriptors, cloud_io, sim  range image + descriptor extractors; PCD/PLY through PCL; the survey simulator
#   2 reloc, maps, rosbag         the relocalization engine (store-free); the map store and its authoring pipeline;
#                                 ROS 1 bags in and out (the only ROS user)
#   3 eval                        the evaluation protocol, the store binding, eval.json (writer and reader)
#   4 check, radio                the thresholds of `radiomap check`; free space, RSSI maps and coverage gaps
#   5 render                      everything that draws (the only VTK / OSMesa user)
#   6 report                      the survey report (HTML + PDF) and the check's image artifacts
#   7 tools                       the `radiomap` command (and the examples, benchmarks, tests)
add_subdirectory(src/core)
add_subdirectory(src/descriptors)
add_subdirectory(src/cloud_io)
add_subdirectory(src/sim)
add_subdirectory(src/reloc)
add_subdirectory(maps)
add_subdirectory(src/rosbag)
add_subdirectory(src/eval)
add_subdirectory(src/check)
add_subdirectory(src/radio)
add_subdirectory(render)
add_subdirectory(render/report)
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
if(RADIOMAP_FUZZ)
  add_subdirectory(fuzz)
endif()
