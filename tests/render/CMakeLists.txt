radiomap_add_test(test_offscreen SOURCES test_offscreen.cpp RENDER LABELS render)
radiomap_add_test(test_png SOURCES test_png.cpp LIBS opencv_core opencv_imgproc opencv_imgcodecs RENDER LABELS render)
