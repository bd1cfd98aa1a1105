# radiomap_reloc (floor 2): the relocalization engine of method.md B-D on plain map data (MapData): the keyframe
# k-d tree, the Wi-Fi scorers, the candidate selection, the scan-matching verification and GICP. It knows nothing of
# the store (eval/store_binding.hpp binds one). PCL (GICP) stays inside registration.cpp.
add_library(radiomap_reloc
  place_index.cpp
  wifi.cpp
  selection.cpp
  scan_match.cpp
  registration.cpp
  relocalizer.cpp
)
add_library(radiomap::reloc ALIAS radiomap_reloc)
target_include_directories(radiomap_reloc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(radiomap_reloc SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(radiomap_reloc PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(radiomap_reloc PUBLIC radiomap::core radiomap::descriptors PRIVATE ${PCL_LIBRARIES})
radiomap_set_warnings(radiomap_reloc)
# GCC 12 reports -Warray-bounds inside Eigen's SSE loads as instantiated by PCL's GICP (a false positive in
# system headers that the pragma cannot reach after inlining).
set_source_files_properties(registration.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
