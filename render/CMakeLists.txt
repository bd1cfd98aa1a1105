# radiomap_render (floor 5): everything that draws. The only library that links VTK and OSMesa. Radio heatmaps,
# coverage gaps, 3D views, relocalization overlays and charts (docs/render.md), over a store or plain site data.
find_package(MPI COMPONENTS C)   # Debian's VTK config refers to MPI::MPI_C
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonColor CommonTransforms FiltersCore FiltersSources FiltersGeneral
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingAnnotation RenderingContextOpenGL2
  ChartsCore ViewsContext2D IOImage InteractionStyle)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET GLOBAL osmesa)

add_library(radiomap_render
  offscreen.cpp
  scene_check.cpp
  canvas.cpp
  view_docs.cpp
  views_2d.cpp
  charts.cpp
  view3d.cpp
  views_store.cpp
  png_codec.cpp
)
# PNGs through libpng itself, not OpenCV's imgcodecs (which loads ~100 libraries at every start: png_codec.hpp).
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
add_library(radiomap::render ALIAS radiomap_render)
target_include_directories(radiomap_render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# OSMesa first, so that the GL entry points resolve to OSMesa rather than glvnd's libGL.
target_link_libraries(radiomap_render
  PUBLIC PkgConfig::OSMESA radiomap::core radiomap::maps radiomap::eval radiomap::radio
  PRIVATE radiomap::cloud_io ${VTK_LIBRARIES} opencv_core opencv_imgproc PNG::PNG ZLIB::ZLIB
          nlohmann_json::nlohmann_json)
radiomap_set_warnings(radiomap_render)
vtk_module_autoinit(TARGETS radiomap_render MODULES ${VTK_LIBRARIES})

# radiomap_enable_rendering(<target>): an executable that renders must export the GLEW shim symbols.
function(radiomap_enable_rendering target)
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  target_link_libraries(${target} PRIVATE PkgConfig::OSMESA radiomap::render)
endfunction()
