# Example programs that use radiomap as a library (built by CI).
# One query through the library.
add_executable(relocalize_one relocalize_one.cpp)
target_link_libraries(relocalize_one PRIVATE radiomap::eval radiomap::cloud_io)
radiomap_set_warnings(relocalize_one)

# The real-data protocols of the engine.
add_executable(real_data_eval real_data_eval.cpp)
target_link_libraries(real_data_eval PRIVATE radiomap::reloc)
target_compile_definitions(real_data_eval PRIVATE RADIOMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
radiomap_set_warnings(real_data_eval)
