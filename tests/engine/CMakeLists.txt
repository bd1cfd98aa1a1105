radiomap_add_test(test_engine_descriptors SOURCES test_descriptors.cpp LIBS radiomap::descriptors LABELS engine)
