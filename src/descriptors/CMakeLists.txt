# radiomap_descriptors (floor 1): the range-image projection and the LiDAR descriptor extractors behind
# make_extractor() (method.md A). Store-free and engine-free: the store builder and the engine both use it.
# OpenCV (dnn, for the ONNX extractor) stays inside the .cpp files.
add_library(radiomap_descriptors
  projection.cpp
  extractors.cpp
  onnx_extractor.cpp
)
add_library(radiomap::descriptors ALIAS radiomap_descriptors)
target_include_directories(radiomap_descriptors PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_descriptors SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(radiomap_descriptors
  PUBLIC radiomap::core
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_dnn)
radiomap_set_warnings(radiomap_descriptors)
