# radiomap_rosbag (alias radiomap::rosbag): ROS 1 bags in (`radiomap import bag`) and out (`simulate --bag`), through
# Debian's rosbag_storage and roscpp serialization (cmake/FindRosbagStorage.cmake). ROS and Boost headers stay in
# import.cpp and export.cpp: the public headers (include/radiomap/rosbag/) are ROS-free, and nothing else links ROS.
find_package(RosbagStorage REQUIRED)
add_library(radiomap_rosbag
  pointcloud2.cpp
  lidar_models.cpp
  import.cpp
  export.cpp
  bag_damage.cpp
)
# The damaged-bag diagnosis (bag_damage.cpp) decompresses chunks with the codecs rosbag_storage uses.
find_package(BZip2 REQUIRED)
find_path(ROSLZ4_INCLUDE_DIR roslz4/lz4s.h REQUIRED)
find_library(ROSLZ4_LIBRARY roslz4 REQUIRED)
add_library(radiomap::rosbag ALIAS radiomap_rosbag)
target_include_directories(radiomap_rosbag PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_rosbag
  PUBLIC radiomap::core
  PRIVATE radiomap::cloud_io nlohmann_json::nlohmann_json Threads::Threads
          RosbagStorage::RosbagStorage BZip2::BZip2 ${ROSLZ4_LIBRARY})
target_include_directories(radiomap_rosbag SYSTEM PRIVATE ${ROSLZ4_INCLUDE_DIR})
radiomap_set_warnings(radiomap_rosbag)
# rosbag's and pluginlib's headers warn under -Wpedantic / -Wshadow; they are system headers, but boost::format's
# templates are instantiated in our files.
set_source_files_properties(import.cpp export.cpp PROPERTIES COMPILE_OPTIONS "-Wno-shadow")
