# FindRosbagStorage: ROS 1 bag reading and writing from Debian 12's packages, without catkin or a ROS workspace.
#
# Packages (scripts/debian-packages.txt): librosbag-storage-dev (rosbag::Bag, bz2 + lz4 chunks), libroscpp-core-dev
# (ros/serialization.h, ros::Time), libsensor-msgs-dev, libnav-msgs-dev, libgeometry-msgs-dev, libstd-msgs-dev
# (the generated message headers).
#
# Debian ships catkin/ament CMake configs for these, but rosbag_storage's config pulls pluginlib's ament config
# (which needs Python's ament_package at configure time) and its pkg-config file requires a pluginlib.pc that does
# not exist. So the headers and the five shared libraries are found directly here.
#
# Result: the imported target RosbagStorage::RosbagStorage and RosbagStorage_FOUND. Link it PRIVATE only: ROS and
# Boost headers must not leak into radiomap's public headers.
find_path(RosbagStorage_INCLUDE_DIR rosbag/bag.h)
find_path(RosbagStorage_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h)
find_path(RosbagStorage_NAV_INCLUDE_DIR nav_msgs/Odometry.h)
find_path(RosbagStorage_SER_INCLUDE_DIR ros/serialization.h)
# pluginlib and class_loader (included by rosbag/bag.h) install under a second directory level (ROS 2 layout).
find_path(RosbagStorage_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(RosbagStorage_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader)
find_path(RosbagStorage_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(RosbagStorage_RCUTILS_INCLUDE_DIR rcutils/shared_library.h PATH_SUFFIXES rcutils)
find_path(RosbagStorage_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
set(_rosbag_libs rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
set(_rosbag_lib_vars "")
foreach(_l IN LISTS _rosbag_libs)
  find_library(RosbagStorage_${_l}_LIBRARY NAMES ${_l})
  list(APPEND _rosbag_lib_vars RosbagStorage_${_l}_LIBRARY)
endforeach()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(RosbagStorage
  REQUIRED_VARS RosbagStorage_INCLUDE_DIR RosbagStorage_MSGS_INCLUDE_DIR RosbagStorage_NAV_INCLUDE_DIR
                RosbagStorage_SER_INCLUDE_DIR RosbagStorage_PLUGINLIB_INCLUDE_DIR
                RosbagStorage_CLASS_LOADER_INCLUDE_DIR RosbagStorage_RCPPUTILS_INCLUDE_DIR
                RosbagStorage_RCUTILS_INCLUDE_DIR RosbagStorage_AMENT_INDEX_INCLUDE_DIR ${_rosbag_lib_vars}
  REASON_FAILURE_MESSAGE
    "install the Debian packages of scripts/debian-packages.txt (scripts/install-deps.sh): librosbag-storage-dev, libroscpp-core-dev, libsensor-msgs-dev, libnav-msgs-dev, libgeometry-msgs-dev, libstd-msgs-dev")

if(RosbagStorage_FOUND AND NOT TARGET RosbagStorage::RosbagStorage)
  add_library(RosbagStorage::RosbagStorage INTERFACE IMPORTED GLOBAL)
  set(_rosbag_link "")
  foreach(_v IN LISTS _rosbag_lib_vars)
    list(APPEND _rosbag_link ${${_v}})
  endforeach()
  set(_rosbag_inc ${RosbagStorage_INCLUDE_DIR} ${RosbagStorage_MSGS_INCLUDE_DIR} ${RosbagStorage_NAV_INCLUDE_DIR}
      ${RosbagStorage_SER_INCLUDE_DIR} ${RosbagStorage_PLUGINLIB_INCLUDE_DIR} ${RosbagStorage_CLASS_LOADER_INCLUDE_DIR}
      ${RosbagStorage_RCPPUTILS_INCLUDE_DIR} ${RosbagStorage_RCUTILS_INCLUDE_DIR}
      ${RosbagStorage_AMENT_INDEX_INCLUDE_DIR})
  list(REMOVE_DUPLICATES _rosbag_inc)
  set_target_properties(RosbagStorage::RosbagStorage PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_rosbag_inc}"
    INTERFACE_INCLUDE_DIRECTORIES "${_rosbag_inc}"
    INTERFACE_LINK_LIBRARIES "${_rosbag_link}")
endif()
mark_as_advanced(RosbagStorage_INCLUDE_DIR RosbagStorage_MSGS_INCLUDE_DIR RosbagStorage_NAV_INCLUDE_DIR
                 RosbagStorage_SER_INCLUDE_DIR RosbagStorage_PLUGINLIB_INCLUDE_DIR
                 RosbagStorage_CLASS_LOADER_INCLUDE_DIR RosbagStorage_RCPPUTILS_INCLUDE_DIR
                 RosbagStorage_RCUTILS_INCLUDE_DIR RosbagStorage_AMENT_INDEX_INCLUDE_DIR ${_rosbag_lib_vars})
