# radiomap_core: the engine. Types, readers/writers, relocalization. Knows nothing of drawing or the command line.
add_library(radiomap_core
  error.cpp
  types.cpp
  lidar_model.cpp
  io/text.cpp
  io/tum.cpp
  io/esp32_log.cpp
  io/kitti_bin.cpp
  io/atomic_file.cpp
)
add_library(radiomap::core ALIAS radiomap_core)
target_include_directories(radiomap_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_link_libraries(radiomap_core PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
radiomap_set_warnings(radiomap_core)

# Engine parts owned by later issues add themselves here (see src/*.cmake).
file(GLOB _radiomap_engine_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS _radiomap_engine_parts)
  include(${part})
endforeach()

add_subdirectory(sim)
