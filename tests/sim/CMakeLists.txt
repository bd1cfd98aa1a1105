# Simulator tests: analytic references (ring elevations, wall distances, path-loss slope, wall attenuation, scan
# timing), brute force (ray casting), PCL reading our PCD files, determinism and bad site files.
radiomap_add_test(test_sim
  SOURCES test_geometry.cpp test_wifi.cpp test_site.cpp test_simulate.cpp test_obstacles.cpp
          test_example_sites.cpp
  LIBS radiomap::sim nlohmann_json::nlohmann_json ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES}
  CLI LABELS sim)
target_include_directories(test_sim SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
add_test(NAME sim_cli_bad_site_exit_3
  COMMAND sh -c "echo '{\"name\": 1}' > ${CMAKE_CURRENT_BINARY_DIR}/bad_site.json; $<TARGET_FILE:radiomap> simulate ${CMAKE_CURRENT_BINARY_DIR}/bad_site.json --out ${CMAKE_CURRENT_BINARY_DIR}/bad_out; test $? -eq 3 && test ! -e ${CMAKE_CURRENT_BINARY_DIR}/bad_out")
set_tests_properties(sim_cli_bad_site_exit_3 PROPERTIES LABELS sim)
