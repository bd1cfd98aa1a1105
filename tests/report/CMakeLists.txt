# Tests of `radiomap check` (threshold logic, JUnit XML, outputs) and `radiomap report` (HTML + PDF).
radiomap_add_test(test_check SOURCES test_check.cpp LIBS radiomap::check nlohmann_json::nlohmann_json LABELS report)
target_compile_definitions(test_check PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")

radiomap_add_test(test_report SOURCES test_report.cpp LIBS radiomap::report nlohmann_json::nlohmann_json RENDER
                  LABELS report)
target_compile_definitions(test_report PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")

# End to end through the real command: the whole pipeline (simulator, store, engine, renderer).
radiomap_add_test(test_report_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json CLI LABELS report)
target_compile_definitions(test_report_cli PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")
