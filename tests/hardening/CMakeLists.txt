# Issue 15 (hardening): PCD files against PCL (writer byte-identical, lying headers refused), and through the real
# command: a full disk, concurrent writers, the simulator's numeric guards, exit codes, strict Wi-Fi logs.
radiomap_add_test(test_pcd_file SOURCES test_pcd_file.cpp
  LIBS radiomap::cloud_io ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES} LABELS hardening)
target_include_directories(test_pcd_file SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
radiomap_add_test(test_hardening_cli SOURCES test_hardening_cli.cpp
  LIBS radiomap::maps nlohmann_json::nlohmann_json CLI LABELS hardening)
radiomap_add_test(test_manifest_schema SOURCES test_manifest_schema.cpp
  LIBS radiomap::maps nlohmann_json::nlohmann_json LABELS hardening)
radiomap_add_test(test_octomap_file SOURCES test_octomap_file.cpp LIBS radiomap::maps ${OCTOMAP_LIBRARIES} LABELS hardening)
target_include_directories(test_octomap_file SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
radiomap_add_test(test_ply_file SOURCES test_ply_file.cpp
  LIBS radiomap::cloud_io ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES} LABELS hardening)
target_include_directories(test_ply_file SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
