# radiomap_report (floor 6): `radiomap report` - the survey report as self-contained HTML and as PDF (cairo:
# Debian's libcairo2-dev; text stays text in the PDF, so pdftotext and search work) - and the image artifacts of
# `radiomap check`.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

add_library(radiomap_report
  document.cpp
  pdf.cpp
  report.cpp
  make_report.cpp
  check_index.cpp
)
add_library(radiomap::report ALIAS radiomap_report)
target_include_directories(radiomap_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(radiomap_report
  PUBLIC radiomap::core radiomap::maps radiomap::eval radiomap::check radiomap::radio radiomap::render
         nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::CAIRO)
radiomap_set_warnings(radiomap_report)
