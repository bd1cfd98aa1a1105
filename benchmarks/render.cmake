# Issue 6: time of each `radiomap render` kind on the mine site (docs/benchmarks/render.md).
if(TARGET radiomap_sim)
  radiomap_add_benchmark(bench_render SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_render.cpp
    LIBS radiomap::render radiomap::sim nlohmann_json::nlohmann_json RENDER)
endif()
