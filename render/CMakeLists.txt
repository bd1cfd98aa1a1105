# radiomap_render: everything that draws. The only library that links VTK and OSMesa.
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
)
add_library(radiomap::render ALIAS radiomap_render)
target_include_directories(radiomap_render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# OSMesa first, so that the GL entry points resolve to OSMesa rather than glvnd's libGL.
target_link_libraries(radiomap_render
  PUBLIC radiomap::core
  PRIVATE PkgConfig::OSMESA ${VTK_LIBRARIES} opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
target_link_libraries(radiomap_render PUBLIC PkgConfig::OSMESA)
radiomap_set_warnings(radiomap_render)
vtk_module_autoinit(TARGETS radiomap_render MODULES ${VTK_LIBRARIES})

# Render features owned by later issues add themselves here (render/*.cmake).
file(GLOB _radiomap_render_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS _radiomap_render_parts)
  include(${part})
endforeach()

# radiomap_add_render_exe(<target>): an executable that renders must export the GLEW shim symbols.
function(radiomap_enable_rendering target)
  set_target_properties(${target} PROPERTIES ENABLE_EXPORTS ON)
  target_link_libraries(${target} PRIVATE PkgConfig::OSMESA radiomap::render)
endfunction()
