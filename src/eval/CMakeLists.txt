# radiomap_eval (floor 3): the evaluation protocol of method.md (Table I) above the engine and the store: the store
# binding (map_data_from_store), the query traversal reader, and eval.json.
add_library(radiomap_eval
  store_binding.cpp
  queries.cpp
  eval.cpp
  eval_json.cpp
  import_lidar2d.cpp
)
add_library(radiomap::eval ALIAS radiomap_eval)
target_include_directories(radiomap_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_eval
  PUBLIC radiomap::reloc radiomap::maps nlohmann_json::nlohmann_json
  PRIVATE radiomap::cloud_io)
radiomap_set_warnings(radiomap_eval)
