# The relocalization engine (method.md A-D) and its evaluation. Owned by "engine".
#
# radiomap_descriptors (radiomap::descriptors): range-image projection + the descriptor extractors behind
#   make_extractor() (descriptor.hpp). Small, store-free: the store builder (maps/) links this one.
# radiomap_reloc (radiomap::reloc): the engine: k-d tree, Wi-Fi scorers, selection, GICP, pipeline, evaluation.
#   The parts bound to maps::Store are added at the end of the configure step, once radiomap_maps exists
#   (maps/ is configured after src/).
# PCL (GICP) and OpenCV (dnn, for the ONNX extractor) stay inside .cpp files.
add_library(radiomap_descriptors
  ${CMAKE_CURRENT_LIST_DIR}/reloc/projection.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reloc/extractors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/reloc/onnx_extractor.cpp
)
add_library(radiomap::descriptors ALIAS radiomap_descriptors)
target_link_libraries(radiomap_descriptors
  PUBLIC radiomap::core
  PRIVATE nlohmann_json::nlohmann_json opencv_core opencv_dnn)
target_include_directories(radiomap_descriptors SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
radiomap_set_warnings(radiomap_descriptors)

set(_radiomap_reloc_sources "")
foreach(_f IN ITEMS place_index.cpp wifi.cpp selection.cpp scan_match.cpp registration.cpp relocalizer.cpp)
  if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/reloc/${_f})
    list(APPEND _radiomap_reloc_sources ${CMAKE_CURRENT_LIST_DIR}/reloc/${_f})
  endif()
endforeach()
add_library(radiomap_reloc ${CMAKE_CURRENT_LIST_DIR}/reloc/engine_info.cpp ${_radiomap_reloc_sources})
add_library(radiomap::reloc ALIAS radiomap_reloc)
target_link_libraries(radiomap_reloc
  PUBLIC radiomap::core radiomap::descriptors
  PRIVATE nlohmann_json::nlohmann_json ${PCL_LIBRARIES})
target_include_directories(radiomap_reloc SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_reloc PRIVATE ${PCL_DEFINITIONS})
radiomap_set_warnings(radiomap_reloc)

# Store-bound parts (pipeline, evaluation): only when the store library exists.
function(_radiomap_reloc_bind_store)
  if(TARGET radiomap_maps)
    foreach(_f IN ITEMS eval.cpp store_binding.cpp)
      if(EXISTS ${PROJECT_SOURCE_DIR}/src/reloc/${_f})
        target_sources(radiomap_reloc PRIVATE ${PROJECT_SOURCE_DIR}/src/reloc/${_f})
      endif()
    endforeach()
    target_link_libraries(radiomap_reloc PUBLIC radiomap_maps)
    if(TARGET radiomap_cloud_io)
      target_link_libraries(radiomap_reloc PUBLIC radiomap_cloud_io)
    endif()
    target_compile_definitions(radiomap_reloc PUBLIC RADIOMAP_HAVE_STORE=1)
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL _radiomap_reloc_bind_store)
# GCC 12 reports -Warray-bounds inside Eigen's SSE loads as instantiated by PCL's GICP (a false positive in
# system headers that the pragma cannot reach after inlining).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/reloc/registration.cpp PROPERTIES COMPILE_OPTIONS
                            "-Wno-array-bounds")
