# radiomap_radio (floor 4): the radio computations on plain data, no store, no drawing, no VTK: the top-down
# free-space grid of a map (from its OctoMap or its cloud), RSSI interpolation that never crosses walls, heatmap
# layers, coverage gaps (radio_map.hpp) and requirements profiles (requirements.hpp). The renderer draws them; the report lists them. OctoMap stays inside
# free_space.cpp.
add_library(radiomap_radio
  radio_map.cpp
  free_space.cpp
  requirements.cpp
)
add_library(radiomap::radio ALIAS radiomap_radio)
target_include_directories(radiomap_radio PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_radio SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(radiomap_radio PUBLIC radiomap::core PRIVATE ${OCTOMAP_LIBRARIES})
radiomap_set_warnings(radiomap_radio)
