# Issue 6 (render views): tests against analytic references, all with DISPLAY unset (radiomap_add_test).
radiomap_add_test(test_views
  SOURCES test_radio_map.cpp test_views_images.cpp test_view3d.cpp
  LIBS radiomap::render nlohmann_json::nlohmann_json opencv_core opencv_imgcodecs ${OCTOMAP_LIBRARIES}
  RENDER LABELS render views)
target_include_directories(test_views PRIVATE ${OCTOMAP_INCLUDE_DIRS})
