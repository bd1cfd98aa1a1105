# The public test data (shared/data/...): -DRADIOMAP_SHARED_DIR=..., else $ENV{RADIOMAP_SHARED_DIR}, else the first of
# ../shared (beside the checkout) and shared/ (inside it) that holds data/. Tests and benchmarks that need
# it skip, saying so, when it is absent.
if(NOT RADIOMAP_SHARED_DIR)
  set(_radiomap_shared "")
  foreach(_cand IN ITEMS "$ENV{RADIOMAP_SHARED_DIR}" "${PROJECT_SOURCE_DIR}/../shared" "${PROJECT_SOURCE_DIR}/shared")
    if(_cand AND EXISTS "${_cand}/data" AND NOT _radiomap_shared)
      get_filename_component(_radiomap_shared "${_cand}" ABSOLUTE)
    endif()
  endforeach()
  if(NOT _radiomap_shared)
    set(_radiomap_shared "${PROJECT_SOURCE_DIR}/../shared")
  endif()
  set(RADIOMAP_SHARED_DIR "${_radiomap_shared}" CACHE PATH "shared/ folder with the public test data")
endif()
if(EXISTS "${RADIOMAP_SHARED_DIR}/data")
  message(STATUS "radiomap: real test data in ${RADIOMAP_SHARED_DIR}/data")
else()
  message(STATUS "radiomap: no real test data at ${RADIOMAP_SHARED_DIR}/data: the real-data tests will skip")
endif()

