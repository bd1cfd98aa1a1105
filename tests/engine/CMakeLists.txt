radiomap_add_test(test_engine_descriptors SOURCES test_descriptors.cpp test_descriptor_fast_path.cpp test_onnx.cpp LIBS radiomap::descriptors LABELS engine)
radiomap_add_test(test_engine_stages SOURCES test_stages.cpp test_registration.cpp test_scan_match.cpp test_profile_check.cpp test_wifi_position.cpp
                  test_selection_scale.cpp LIBS radiomap::reloc LABELS engine)
radiomap_add_test(test_engine_pipeline SOURCES test_pipeline.cpp test_eval_runs.cpp LIBS radiomap::reloc radiomap::eval nlohmann_json::nlohmann_json
                  LABELS engine)
radiomap_add_test(test_engine_gicp SOURCES test_gicp.cpp LIBS radiomap::reloc radiomap::sim LABELS engine)
radiomap_add_test(test_engine_wifi_real SOURCES test_wifi_real.cpp LIBS radiomap::maps radiomap::eval LABELS engine)
radiomap_add_test(test_engine_descriptor_store SOURCES test_descriptor_store.cpp LIBS radiomap::maps LABELS engine)
