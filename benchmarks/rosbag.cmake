# ROS 1 bag import throughput beside cat (issue 13).
radiomap_add_benchmark(bench_rosbag SOURCES ${CMAKE_CURRENT_LIST_DIR}/bench_rosbag.cpp LIBS radiomap::rosbag radiomap::sim)
