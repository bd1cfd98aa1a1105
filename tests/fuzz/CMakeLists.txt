# The fuzz targets' smoke runs (issue 15): every target of fuzz/targets.cmake, built with Clang under ASan + UBSan in
# ${PROJECT_BINARY_DIR}/fuzz by the test `fuzz_build` (scripts/fuzz.py build), then run for a few thousand fixed-seed
# executions over its seed corpus, so that CI keeps every target compiling and clean. The long campaign is
# `make fuzz` (docs/reliability.md). Without Clang and libFuzzer (clang, libclang-rt-14-dev) there are no such tests.
include(${PROJECT_SOURCE_DIR}/fuzz/targets.cmake)
find_program(RADIOMAP_FUZZ_CLANGXX NAMES clang++-14 clang++)
set(_libfuzzer "")
if(RADIOMAP_FUZZ_CLANGXX)
  execute_process(COMMAND ${RADIOMAP_FUZZ_CLANGXX} -print-file-name=libclang_rt.fuzzer-x86_64.a
                  OUTPUT_VARIABLE _libfuzzer OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
find_program(RADIOMAP_PYTHON3_FUZZ python3)
if(RADIOMAP_FUZZ_CLANGXX AND _libfuzzer AND EXISTS "${_libfuzzer}" AND RADIOMAP_PYTHON3_FUZZ)
  set(_dir ${PROJECT_BINARY_DIR}/fuzz)
  set(_launcher "")
  if(CMAKE_CXX_COMPILER_LAUNCHER)
    set(_launcher --launcher ${CMAKE_CXX_COMPILER_LAUNCHER})
  endif()
  add_test(NAME fuzz_build COMMAND ${RADIOMAP_PYTHON3_FUZZ} ${PROJECT_SOURCE_DIR}/scripts/fuzz.py build ${_dir} ${_launcher})
  set_tests_properties(fuzz_build PROPERTIES FIXTURES_SETUP radiomap_fuzz TIMEOUT 5400 LABELS fuzz)
  foreach(t IN LISTS RADIOMAP_FUZZ_TARGETS)
    add_test(NAME fuzz_smoke_${t} COMMAND ${RADIOMAP_PYTHON3_FUZZ} ${PROJECT_SOURCE_DIR}/scripts/fuzz.py smoke ${_dir} ${t})
    set_tests_properties(fuzz_smoke_${t} PROPERTIES FIXTURES_REQUIRED radiomap_fuzz TIMEOUT 300 LABELS fuzz)
  endforeach()
else()
  message(STATUS "radiomap: no clang++ with libFuzzer (clang, libclang-rt-14-dev): no fuzz smoke tests")
endif()
