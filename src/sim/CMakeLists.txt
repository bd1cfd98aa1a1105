# radiomap_sim (floor 1): the survey simulator (sites, wall geometry + LiDAR ray casting, ESP32 Wi-Fi model,
# DLO-like trajectories). No PCL: scans are written by core's PCD writer (radiomap/io/cloud_write.hpp).
add_library(radiomap_sim
  site.cpp
  site_limits.cpp
  geometry.cpp
  wifi.cpp
  trajectory.cpp
  simulate.cpp
)
add_library(radiomap::sim ALIAS radiomap_sim)
target_include_directories(radiomap_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_sim
  PUBLIC radiomap::core
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
radiomap_set_warnings(radiomap_sim)
