# radiomap_maps (floor 2): the map store (read side store.hpp, write side build.hpp), verify, info and export.
# PCL only through radiomap_cloud_io, OctoMap privately: its public headers include neither.
add_library(radiomap_maps
  src/sha256.cpp
  src/layers.cpp
  src/config.cpp
  src/manifest.cpp
  src/store.cpp
  src/inputs.cpp
  src/stages.cpp
  src/octomap_insert.cpp
  src/store_writer.cpp
  src/build.cpp
  src/store_lock.cpp
  src/store_cache.cpp
  src/octomap_file.cpp
  src/manifest_schema.cpp
  src/verify.cpp
  src/export.cpp
)
add_library(radiomap::maps ALIAS radiomap_maps)
target_include_directories(radiomap_maps PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_maps SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(radiomap_maps
  PUBLIC radiomap::core radiomap::cloud_io radiomap::descriptors
  PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto ${OCTOMAP_LIBRARIES})
radiomap_set_warnings(radiomap_maps)
