find_package(benchmark REQUIRED)
# radiomap_add_benchmark(<name> SOURCES <files...> [LIBS <targets...>] [RENDER])
function(radiomap_add_benchmark name)
  cmake_parse_arguments(B "RENDER" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE radiomap::core benchmark::benchmark ${B_LIBS})
  target_compile_definitions(${name} PRIVATE RADIOMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADIOMAP_SHARED_DIR="${RADIOMAP_SHARED_DIR}")
  if(B_RENDER)
    radiomap_enable_rendering(${name})
  endif()
  radiomap_set_warnings(${name})
endfunction()

# The engine (docs/benchmarks/engine.md).
radiomap_add_benchmark(bench_engine SOURCES bench_engine.cpp LIBS radiomap::reloc)
# The map store (docs/benchmarks/maps.md).
radiomap_add_benchmark(bench_maps SOURCES bench_maps.cpp LIBS radiomap::maps nlohmann_json::nlohmann_json)
# Each `radiomap render` kind on the mine site (docs/benchmarks/render.md).
radiomap_add_benchmark(bench_render SOURCES bench_render.cpp
  LIBS radiomap::render radiomap::sim nlohmann_json::nlohmann_json RENDER)
# `radiomap report` (HTML + PDF writing) and `radiomap check` (threshold logic + JUnit XML).
radiomap_add_benchmark(bench_report SOURCES bench_report.cpp
  LIBS radiomap::report radiomap::check nlohmann_json::nlohmann_json RENDER)
# The simulator: single sweeps, whole example sites in memory and written to disk.
radiomap_add_benchmark(bench_sim SOURCES bench_sim.cpp LIBS radiomap::sim)
# ROS 1 bag import throughput beside `cat BAG > /dev/null` (issue 13; docs/benchmarks/rosbag.md).
radiomap_add_benchmark(bench_rosbag SOURCES bench_rosbag.cpp LIBS radiomap::rosbag radiomap::sim)
# Side by side with peers built outside the repository (only when their paths are given; benchmarks/peers/run.sh).
add_subdirectory(peers)
# The whole query on a real store, stage by stage, wall and CPU time (docs/benchmarks/engine.md).
add_executable(query_timing query_timing.cpp)
target_link_libraries(query_timing PRIVATE radiomap::eval)
radiomap_set_warnings(query_timing)
