# The floors of the libraries (docs/architecture.md): every include and every link goes to a lower floor.
add_test(NAME architecture_floors
  COMMAND ${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_floors.py ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_floors_finds_violations
  COMMAND ${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_floors.py --self-test)
set_tests_properties(architecture_floors architecture_floors_finds_violations PROPERTIES LABELS core)
# The docs' images are the demo's own figures (docs/images/SOURCES.txt, `make docs-images`).
add_test(NAME docs_images
  COMMAND ${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_images.py ${PROJECT_SOURCE_DIR})
add_test(NAME docs_images_finds_violations
  COMMAND ${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs_images.py --self-test)
set_tests_properties(docs_images docs_images_finds_violations PROPERTIES LABELS core)
