# radiomap_check: the threshold logic of `radiomap check` (thresholds file, JUnit XML, check summary JSON) and
# all-or-nothing output folders. No drawing, no command line.
add_library(radiomap_check
  ${CMAKE_CURRENT_LIST_DIR}/check/thresholds.cpp
  ${CMAKE_CURRENT_LIST_DIR}/check/check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/check/output_dir.cpp
)
add_library(radiomap::check ALIAS radiomap_check)
target_include_directories(radiomap_check PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include>)
target_link_libraries(radiomap_check PUBLIC radiomap::core nlohmann_json::nlohmann_json)
radiomap_set_warnings(radiomap_check)
