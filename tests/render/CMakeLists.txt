radiomap_add_test(test_offscreen SOURCES test_offscreen.cpp RENDER LABELS render)
