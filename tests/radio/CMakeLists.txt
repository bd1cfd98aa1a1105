# The radio computations (free space, interpolation, gaps) on plain data: no renderer linked (radiomap_radio is
# usable without VTK), against analytic references; OctoMap files are made here with OctoMap itself.
radiomap_add_test(test_radio SOURCES test_radio_map.cpp LIBS radiomap::radio ${OCTOMAP_LIBRARIES} LABELS radio views)
target_include_directories(test_radio SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
