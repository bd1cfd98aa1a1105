# The `radiomap` command: argument parsing only; every subcommand calls the libraries.
add_executable(radiomap
  main.cpp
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
)
target_link_libraries(radiomap PRIVATE radiomap::core CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(lib radiomap_sim radiomap_maps radiomap_reloc radiomap_check radiomap_report)
  if(TARGET ${lib})
    target_link_libraries(radiomap PRIVATE ${lib})
  endif()
endforeach()
radiomap_enable_rendering(radiomap)
radiomap_set_warnings(radiomap)
install(TARGETS radiomap RUNTIME DESTINATION bin)
