# Benchmarks of the map store (issue 4); results in docs/benchmarks/maps.md.
radiomap_add_benchmark(bench_maps SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_maps.cpp
  LIBS radiomap::maps nlohmann_json::nlohmann_json)
