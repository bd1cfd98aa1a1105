# Tests of `radiomap check` (threshold logic, JUnit XML, outputs) and `radiomap report` (HTML + PDF).
# The JUnit schema check needs Debian's python3 with python3-lxml (scripts/debian-packages.txt).
find_program(RADIOMAP_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT RADIOMAP_PYTHON3)
  find_program(RADIOMAP_PYTHON3 python3 REQUIRED)
endif()

if(TARGET radiomap_check)
  radiomap_add_test(test_check SOURCES test_check.cpp LIBS radiomap_check nlohmann_json::nlohmann_json LABELS report)
  target_compile_definitions(test_check PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")
endif()

if(TARGET radiomap_report)
  radiomap_add_test(test_report SOURCES test_report.cpp LIBS radiomap_report nlohmann_json::nlohmann_json RENDER
                    LABELS report)
  target_compile_definitions(test_report PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")
endif()

# End to end through the real command: needs the whole pipeline (simulator, store, engine, renderer).
if(TARGET radiomap_report AND TARGET radiomap_reloc AND TARGET radiomap_sim AND RADIOMAP_REPORT_HAS_STORE)
  radiomap_add_test(test_report_cli SOURCES test_cli.cpp LIBS nlohmann_json::nlohmann_json CLI LABELS report)
  target_compile_definitions(test_report_cli PRIVATE RADIOMAP_PYTHON3="${RADIOMAP_PYTHON3}")
endif()
