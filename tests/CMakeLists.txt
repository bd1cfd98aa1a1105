find_package(GTest REQUIRED)
include(GoogleTest)

# radiomap_add_test(<name> SOURCES <files...> [LIBS <targets...>] [RENDER] [CLI] [LABELS <labels...>])
# One GoogleTest executable; every TEST becomes a CTest test. RENDER links the off-screen renderer. CLI: the tests
# run the `radiomap` command (RADIOMAP_EXE), so they are built after it; the others do not wait for it.
function(radiomap_add_test name)
  cmake_parse_arguments(T "RENDER;CLI" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE radiomap::core GTest::gtest GTest::gtest_main ${T_LIBS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # tests/common/*.hpp
  target_compile_definitions(${name} PRIVATE
    RADIOMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    RADIOMAP_BINARY_DIR="${PROJECT_BINARY_DIR}"
    RADIOMAP_SHARED_DIR="${RADIOMAP_SHARED_DIR}")
  if(T_CLI)
    target_compile_definitions(${name} PRIVATE RADIOMAP_EXE="$<TARGET_FILE:radiomap>")
    add_dependencies(${name} radiomap)
  endif()
  if(T_RENDER)
    radiomap_enable_rendering(${name})
  endif()
  radiomap_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "DISPLAY=" LABELS "${T_LABELS}")
endfunction()

# The JUnit schema check and the architecture check need Debian's python3 (with python3-lxml for the former; see
# scripts/debian-packages.txt).
find_program(RADIOMAP_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT RADIOMAP_PYTHON3)
  find_program(RADIOMAP_PYTHON3 python3 REQUIRED)
endif()

# One folder per floor of libraries (docs/architecture.md), bottom up.
add_subdirectory(core)
add_subdirectory(sim)
add_subdirectory(engine)
add_subdirectory(maps)
add_subdirectory(rosbag)
add_subdirectory(radio)
add_subdirectory(render)
add_subdirectory(views)
add_subdirectory(report)
add_subdirectory(architecture)
# The sweep over the example sites (scripts/sweep.py): its table reader and one tiny site through the real command.
add_subdirectory(sweep)
add_subdirectory(hardening)  # issue 15: full disks, the store lock, lying headers, the manifest schema
add_subdirectory(fuzz)       # issue 15: the fuzz targets' smoke runs

# Formatting (.clang-format) is part of the suite: the same check as `make format-check`; `make format` mends it.
find_program(RADIOMAP_CLANG_FORMAT clang-format REQUIRED)
add_test(NAME format_check
  COMMAND sh -c "find src maps render tools tests examples benchmarks fuzz \\( -name '*.cpp' -o -name '*.hpp' \\) | sort | xargs '${RADIOMAP_CLANG_FORMAT}' --dry-run --Werror"
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(format_check PROPERTIES LABELS core)

# BENCHMARKS.md is assembled from docs/benchmarks/*.md: a result written into it directly would be lost the next time
# it is regenerated (as 700 lines once were), so the suite fails until the pages hold it.
add_test(NAME benchmarks_md_in_sync COMMAND bash scripts/make-benchmarks-md.sh --check
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(benchmarks_md_in_sync PROPERTIES LABELS core)
