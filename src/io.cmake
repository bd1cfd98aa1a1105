# Readers owned by the map-authoring issue (issue 4). See docs/store.md for every format.
# - radiomap_core gets the PCL-free ones: KITTI poses + times, scan directories, WiGLE CSV, ILC path files,
#   SE(3) interpolation on a trajectory.
# - radiomap_cloud_io (alias radiomap::cloud_io) is a separate small target for PCD / PLY through PCL, so that
#   radiomap_core stays light; radiomap_maps links it publicly.
target_sources(radiomap_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/interpolate.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/kitti_poses.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/scan_dir.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/wigle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/io/ilc.cpp
)

add_library(radiomap_cloud_io ${CMAKE_CURRENT_LIST_DIR}/io/cloud.cpp)
add_library(radiomap::cloud_io ALIAS radiomap_cloud_io)
target_link_libraries(radiomap_cloud_io PUBLIC radiomap::core PRIVATE ${PCL_LIBRARIES})
target_include_directories(radiomap_cloud_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_cloud_io PRIVATE ${PCL_DEFINITIONS})
radiomap_set_warnings(radiomap_cloud_io)
