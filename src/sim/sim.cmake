# radiomap_sim: the survey simulator (sites, wall geometry + ray casting, ESP32 Wi-Fi model, trajectories).
# PCL is used by pcd.cpp only (binary PCD writer) and stays out of the public headers.
add_library(radiomap_sim
  ${CMAKE_CURRENT_LIST_DIR}/site.cpp
  ${CMAKE_CURRENT_LIST_DIR}/geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wifi.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trajectory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pcd.cpp
)
add_library(radiomap::sim ALIAS radiomap_sim)
target_include_directories(radiomap_sim PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include>)
target_link_libraries(radiomap_sim
  PUBLIC radiomap::core Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json Threads::Threads ${PCL_IO_LIBRARIES} ${PCL_COMMON_LIBRARIES})
target_include_directories(radiomap_sim SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_sim PRIVATE ${PCL_DEFINITIONS})
radiomap_set_warnings(radiomap_sim)
