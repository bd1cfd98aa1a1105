# radiomap_reloc (floor 2): the relocalization engine of method.md B-D on plain map data (MapData): the keyframe
# k-d tree, the Wi-Fi scorers, the candidate selection, the scan-matching verification and GICP. It knows nothing of
# the store (eval/store_binding.hpp binds one). The GICP is radiomap's own (gicp.cpp: Eigen + nanoflann).
add_library(radiomap_reloc
  place_index.cpp
  wifi.cpp
  wifi_groups.cpp
  wifi_position.cpp
  selection.cpp
  selection_scale.cpp
  scan_match.cpp
  profile_check.cpp
  gicp.cpp
  relocalizer.cpp
)
add_library(radiomap::reloc ALIAS radiomap_reloc)
target_include_directories(radiomap_reloc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_reloc PUBLIC radiomap::core radiomap::descriptors PRIVATE Threads::Threads)
radiomap_set_warnings(radiomap_reloc)
