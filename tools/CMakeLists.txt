# The `radiomap` command (floor 7): argument parsing only; every subcommand calls the libraries.
add_executable(radiomap
  main.cpp
  engine_options.cpp
  cmd_doctor.cpp
  cmd_simulate.cpp
  cmd_build.cpp
  cmd_info.cpp
  cmd_verify.cpp
  cmd_export.cpp
  cmd_query.cpp
  cmd_eval.cpp
  cmd_render.cpp
  cmd_report.cpp
  cmd_check.cpp
  cmd_import.cpp
  cmd_import_ilc.cpp
  cmd_import_lidar2d.cpp
  wifi_options.cpp
)
target_link_libraries(radiomap PRIVATE
  radiomap::core radiomap::cloud_io radiomap::sim radiomap::maps radiomap::reloc radiomap::eval radiomap::rosbag
  radiomap::check radiomap::report CLI11::CLI11 nlohmann_json::nlohmann_json)
radiomap_enable_rendering(radiomap)
radiomap_set_warnings(radiomap)
install(TARGETS radiomap RUNTIME DESTINATION bin)
