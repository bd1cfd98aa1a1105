# radiomap_sim (floor 1): the survey simulator (sites, wall geometry + LiDAR ray casting, ESP32 Wi-Fi model,
# DLO-like trajectories). PCL is used by pcd.cpp only (binary PCD writer) and stays out of the public headers.
add_library(radiomap_sim
  site.cpp
  geometry.cpp
  wifi.cpp
  trajectory.cpp
  simulate.cpp
  pcd.cpp
)
add_library(radiomap::sim ALIAS radiomap_sim)
target_include_directories(radiomap_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_sim SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_sim PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(radiomap_sim
  PUBLIC radiomap::core
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})
radiomap_set_warnings(radiomap_sim)
