# Tests of the map authoring and the store. Fast: small synthetic surveys, two real data sets.
radiomap_add_test(test_maps_readers SOURCES test_readers.cpp LIBS radiomap::maps LABELS maps)
radiomap_add_test(test_maps_store SOURCES test_store.cpp LIBS radiomap::maps radiomap::eval nlohmann_json::nlohmann_json ${OCTOMAP_LIBRARIES} CLI LABELS maps)
target_include_directories(test_maps_store SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
radiomap_add_test(test_maps_octomap_insert SOURCES test_octomap_insert.cpp LIBS radiomap::maps radiomap::sim ${OCTOMAP_LIBRARIES} LABELS maps)
target_include_directories(test_maps_octomap_insert SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
radiomap_add_test(test_maps_import_ilc SOURCES test_import_ilc.cpp LIBS radiomap::maps CLI LABELS maps)
radiomap_add_test(test_maps_layers SOURCES test_layers.cpp LIBS radiomap::maps LABELS maps)
target_include_directories(test_maps_layers PRIVATE ${PROJECT_SOURCE_DIR}/maps/src)
