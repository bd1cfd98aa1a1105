# Issue 6: radio heatmaps, coverage gaps, 3D views, relocalization overlays and charts (docs/render.md).
target_sources(radiomap_render PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/radio_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/free_space.cpp
  ${CMAKE_CURRENT_LIST_DIR}/canvas.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_docs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/views_2d.cpp
)
target_link_libraries(radiomap_render PRIVATE ${OCTOMAP_LIBRARIES})
target_include_directories(radiomap_render PRIVATE ${OCTOMAP_INCLUDE_DIRS})
if(TARGET radiomap_cloud_io)
  target_link_libraries(radiomap_render PRIVATE radiomap_cloud_io)
  target_compile_definitions(radiomap_render PRIVATE RADIOMAP_RENDER_HAS_CLOUD_IO=1)
endif()
target_sources(radiomap_render PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/charts.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view3d.cpp
)
# The Store overloads exist when the store library is built (maps/ is added before render/).
if(TARGET radiomap_maps)
  target_sources(radiomap_render PRIVATE ${CMAKE_CURRENT_LIST_DIR}/views_store.cpp)
  target_link_libraries(radiomap_render PUBLIC radiomap::maps)
endif()
