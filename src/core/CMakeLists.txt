# radiomap_core (floor 0): types, the one error policy, the LiDAR model, SE(3) interpolation, progress reporting and
# the PCL-free readers and writers (TUM, KITTI poses and .bin scans, ESP32 logs, WiGLE CSV, ILC paths, scan
# folders, atomic files), the one validating JSON reader, the one point-cloud writer (binary PCD / PLY, no PCL),
# voxel keys and downsampling (voxel.hpp) and pi (angles.hpp). Knows nothing of drawing or of the command line.
add_library(radiomap_core
  error.cpp
  types.cpp
  lidar_model.cpp
  interpolate.cpp
  voxel.cpp
  io/text.cpp
  io/tum.cpp
  io/esp32_log.cpp
  io/kitti_bin.cpp
  io/kitti_poses.cpp
  io/scan_dir.cpp
  io/wigle.cpp
  io/ilc.cpp
  io/atomic_file.cpp
  io/cloud_write.cpp
  io/json_reader.cpp
  io/staged_dir.cpp
  io/ilc_import.cpp
  io/file_writer.cpp
  io/pcd_file.cpp
  io/ply_file.cpp
)
add_library(radiomap::core ALIAS radiomap_core)
target_include_directories(radiomap_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(radiomap_core PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
radiomap_set_warnings(radiomap_core)
