# radiomap_maps (alias radiomap::maps): the map store (read side store.hpp, write side build.hpp), verify, info and
# export. Links PCL only through radiomap_cloud_io and OctoMap privately; its public headers include neither.
add_library(radiomap_maps
  ${CMAKE_CURRENT_LIST_DIR}/src/sha256.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/layers.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/voxel.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/store.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/build.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/verify.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/export.cpp
)
add_library(radiomap::maps ALIAS radiomap_maps)
target_include_directories(radiomap_maps PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include>)
target_include_directories(radiomap_maps SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(radiomap_maps
  PUBLIC radiomap::core radiomap::cloud_io
  PRIVATE nlohmann_json::nlohmann_json OpenSSL::Crypto ${OCTOMAP_LIBRARIES})
# The descriptor extractors (make_extractor) come from the engine's store-free library when it exists.
if(TARGET radiomap_descriptors)
  target_link_libraries(radiomap_maps PUBLIC radiomap_descriptors)
  target_compile_definitions(radiomap_maps PRIVATE RADIOMAP_HAVE_DESCRIPTORS=1)
endif()
radiomap_set_warnings(radiomap_maps)
