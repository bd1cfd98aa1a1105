# libFuzzer targets for every reader radiomap has (issue 15; fuzz/README.md). Configured only with Clang and
# -DRADIOMAP_FUZZ=ON, normally by scripts/fuzz.py into build/fuzz (CMAKE_BUILD_TYPE=Sanitize: ASan + UBSan, and the
# coverage instrumentation libFuzzer needs on every radiomap library). `cmake --build build/fuzz --target fuzz_targets`
# builds the targets and the seed corpora (build/fuzz/seeds/<target>/, made by make_seeds from the examples).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "radiomap: RADIOMAP_FUZZ needs Clang (libFuzzer); configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)

add_custom_target(fuzz_targets)

set(_seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
add_executable(make_seeds make_seeds.cpp)
target_link_libraries(make_seeds PRIVATE radiomap::maps radiomap::eval radiomap::cloud_io ${PCL_IO_LIBRARIES}
                                         ${PCL_COMMON_LIBRARIES})
target_include_directories(make_seeds SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(make_seeds PRIVATE ${PCL_DEFINITIONS})
add_custom_command(OUTPUT ${_seeds}/store/manifest.json
  COMMAND make_seeds ${PROJECT_SOURCE_DIR} ${_seeds}
  DEPENDS make_seeds ${PROJECT_SOURCE_DIR}/examples/sites/corridors.json ${PROJECT_SOURCE_DIR}/examples/sites/mine.json
  COMMENT "fuzz seed corpora from the examples")
add_custom_target(fuzz_seeds DEPENDS ${_seeds}/store/manifest.json)
add_dependencies(fuzz_targets fuzz_seeds)

foreach(t IN LISTS RADIOMAP_FUZZ_TARGETS)
  set(exe fuzz_${t})
  add_executable(${exe} fuzz_${t}.cpp)
  target_compile_options(${exe} PRIVATE -fsanitize=fuzzer)
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/maps/src)
  target_link_libraries(${exe} PRIVATE radiomap::core radiomap::cloud_io radiomap::maps radiomap::sim
                                       radiomap::check radiomap::eval nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES})
  target_include_directories(${exe} SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
  target_compile_definitions(${exe} PRIVATE RADIOMAP_FUZZ_SEED_STORE="${_seeds}/store")
  add_dependencies(fuzz_targets ${exe})
endforeach()
