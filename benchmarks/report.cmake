# Benchmarks of `radiomap report` (HTML + PDF writing) and `radiomap check` (threshold logic + JUnit XML).
if(TARGET radiomap_report AND TARGET radiomap_check)
  radiomap_add_benchmark(bench_report SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_report.cpp
                         LIBS radiomap_report radiomap_check nlohmann_json::nlohmann_json RENDER)
endif()
