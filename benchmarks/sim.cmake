# Simulator benchmarks: single sweeps, whole example sites in memory and written to disk.
radiomap_add_benchmark(bench_sim SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_sim.cpp LIBS radiomap::sim)
