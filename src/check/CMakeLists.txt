# radiomap_check (floor 4): the threshold logic of `radiomap check` (thresholds file, JUnit XML, check summary JSON)
# and all-or-nothing output folders. No drawing, no command line.
add_library(radiomap_check
  thresholds.cpp
  check.cpp
  output_dir.cpp
)
add_library(radiomap::check ALIAS radiomap_check)
target_include_directories(radiomap_check PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_check PUBLIC radiomap::core radiomap::eval nlohmann_json::nlohmann_json)
radiomap_set_warnings(radiomap_check)
