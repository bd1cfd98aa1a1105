# radiomap_report: `radiomap report` - the survey report as self-contained HTML and as PDF (cairo: Debian's
# libcairo2-dev; text stays text in the PDF, so pdftotext and search work).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

set(_radiomap_report_sources
  ${CMAKE_CURRENT_LIST_DIR}/report/document.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report/pdf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/report/report.cpp)
# The store-level entry points need the store (radiomap_maps) and the renderer's views.
if(TARGET radiomap_maps AND EXISTS ${CMAKE_CURRENT_LIST_DIR}/views.cmake)
  list(APPEND _radiomap_report_sources ${CMAKE_CURRENT_LIST_DIR}/report/make_report.cpp)
  set(RADIOMAP_REPORT_HAS_STORE ON CACHE INTERNAL "radiomap_report has make_report (store + views)")
else()
  set(RADIOMAP_REPORT_HAS_STORE OFF CACHE INTERNAL "radiomap_report has make_report (store + views)")
endif()
add_library(radiomap_report ${_radiomap_report_sources})
add_library(radiomap::report ALIAS radiomap_report)
target_include_directories(radiomap_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/report/include>)
target_link_libraries(radiomap_report
  PUBLIC radiomap::core radiomap::render radiomap_check nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO)
if(RADIOMAP_REPORT_HAS_STORE)
  target_link_libraries(radiomap_report PUBLIC radiomap_maps)
  target_compile_definitions(radiomap_report PUBLIC RADIOMAP_REPORT_HAS_STORE=1)
endif()
radiomap_set_warnings(radiomap_report)
