# Example programs that use radiomap as a library (built and run by CI).
file(GLOB _radiomap_example_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part IN LISTS _radiomap_example_parts)
  include(${part})
endforeach()
