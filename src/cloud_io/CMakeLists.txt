# radiomap_cloud_io (floor 1): PCD / PLY point clouds through PCL, in a target of its own so that radiomap_core stays
# light. PCL stays inside cloud.cpp.
add_library(radiomap_cloud_io cloud.cpp)
add_library(radiomap::cloud_io ALIAS radiomap_cloud_io)
target_include_directories(radiomap_cloud_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_cloud_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_cloud_io PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(radiomap_cloud_io PUBLIC radiomap::core PRIVATE ${PCL_LIBRARIES})
radiomap_set_warnings(radiomap_cloud_io)
