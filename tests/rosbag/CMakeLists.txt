# Tests of issue 13 (ROS 1 bags in and out, eval's TUM / CSV results). The bag tests write their bags through
# rosbag_storage themselves, so they link it (nothing else of radiomap does but radiomap_rosbag).
radiomap_add_test(test_lidar_models SOURCES test_lidar_models.cpp
  LIBS radiomap::rosbag radiomap_descriptors LABELS rosbag)
radiomap_add_test(test_bag_import SOURCES test_bag_import.cpp
  LIBS radiomap::cloud_io radiomap::rosbag RosbagStorage::RosbagStorage nlohmann_json::nlohmann_json CLI
  LABELS rosbag)
set_source_files_properties(test_bag_import.cpp PROPERTIES COMPILE_OPTIONS "-Wno-shadow")
# The corridors example site through bags: simulate --bag -> import -> build / eval, compared with the files.
radiomap_add_test(test_bag_roundtrip SOURCES test_bag_roundtrip.cpp LIBS nlohmann_json::nlohmann_json Eigen3::Eigen
  CLI LABELS rosbag)
