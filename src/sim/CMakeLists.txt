# radiomap_sim: the survey simulator (sites, LiDAR ray casting, ESP32 Wi-Fi model, DLO-like trajectories).
file(GLOB _radiomap_sim_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS _radiomap_sim_parts)
  include(${part})
endforeach()
