# The render views: tests against analytic references, all with DISPLAY unset (radiomap_add_test).
radiomap_add_test(test_views
  SOURCES test_views_images.cpp test_view3d.cpp
  LIBS radiomap::render nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs
  RENDER LABELS render views)
