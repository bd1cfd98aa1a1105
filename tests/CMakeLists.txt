find_package(GTest REQUIRED)
include(GoogleTest)

# The public test data (shared/data/...): -DRADIOMAP_SHARED_DIR=..., else $ENV{RADIOMAP_SHARED_DIR}, else the first of
# ../shared (beside the checkout) and shared/ (inside it) that holds data/. Tests that need it skip, saying so, when
# it is absent.
if(NOT RADIOMAP_SHARED_DIR)
  set(_radiomap_shared "")
  foreach(_cand IN ITEMS "$ENV{RADIOMAP_SHARED_DIR}" "${PROJECT_SOURCE_DIR}/../shared" "${PROJECT_SOURCE_DIR}/shared")
    if(_cand AND EXISTS "${_cand}/data" AND NOT _radiomap_shared)
      get_filename_component(_radiomap_shared "${_cand}" ABSOLUTE)
    endif()
  endforeach()
  if(NOT _radiomap_shared)
    set(_radiomap_shared "${PROJECT_SOURCE_DIR}/../shared")
  endif()
  set(RADIOMAP_SHARED_DIR "${_radiomap_shared}" CACHE PATH "shared/ folder with the public test data")
endif()
if(EXISTS "${RADIOMAP_SHARED_DIR}/data")
  message(STATUS "radiomap: real test data in ${RADIOMAP_SHARED_DIR}/data")
else()
  message(STATUS "radiomap: no real test data at ${RADIOMAP_SHARED_DIR}/data: the real-data tests will skip")
endif()

# radiomap_add_test(<name> SOURCES <files...> [LIBS <targets...>] [RENDER] [CLI] [LABELS <labels...>])
# One GoogleTest executable; every TEST becomes a CTest test. RENDER links the off-screen renderer. CLI: the tests
# run the `radiomap` command (RADIOMAP_EXE), so they are built after it; the others do not wait for it.
function(radiomap_add_test name)
  cmake_parse_arguments(T "RENDER;CLI" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE radiomap::core GTest::gtest GTest::gtest_main ${T_LIBS})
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

file(GLOB _radiomap_test_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS _radiomap_test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# Formatting (.clang-format) is part of the suite: the same check as `make format-check`; `make format` mends it.
find_program(RADIOMAP_CLANG_FORMAT clang-format)
if(RADIOMAP_CLANG_FORMAT)
  add_test(NAME format_check
    COMMAND sh -c "find src maps render tools tests examples benchmarks \\( -name '*.cpp' -o -name '*.hpp' \\) | sort | xargs '${RADIOMAP_CLANG_FORMAT}' --dry-run --Werror"
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(format_check PROPERTIES LABELS core)
else()
  message(STATUS "radiomap: clang-format not found: no format_check test")
endif()
