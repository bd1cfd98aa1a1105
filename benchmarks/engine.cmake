# Engine benchmarks (issue 5). Results: docs/benchmarks/engine.md.
radiomap_add_benchmark(bench_engine SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_engine.cpp LIBS radiomap::reloc)
