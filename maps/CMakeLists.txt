# radiomap_maps: the map store and the authoring pipeline (build, append, verify, export).
# Its sources are listed in maps/*.cmake by the authoring issue.
file(GLOB _radiomap_maps_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS _radiomap_maps_parts)
  include(${part})
endforeach()
