# Side-by-side benchmarks against peers built OUTSIDE the repository (none of their code is here). Each
# executable exists only when its peer's path is given; benchmarks/peers/run.sh fetches nothing itself, it says
# how to get each peer, configures this build with the paths and runs the comparisons (docs/benchmarks/peers.md).
#   -DRADIOMAP_PEER_SMALL_GICP=<small_gicp install prefix>  -> peer_gicp (registration; PCL and, when found,
#                                                              Debian's libopen3d-dev as further peers)
set(RADIOMAP_PEER_SMALL_GICP "" CACHE PATH "install prefix of koide3/small_gicp for peer_gicp (benchmarks/peers)")
if(RADIOMAP_PEER_SMALL_GICP)
  find_package(small_gicp REQUIRED PATHS ${RADIOMAP_PEER_SMALL_GICP} NO_DEFAULT_PATH)
  add_executable(peer_gicp gicp_side_by_side.cpp)
  target_link_libraries(peer_gicp PRIVATE radiomap::reloc radiomap::eval small_gicp::small_gicp nlohmann_json::nlohmann_json
                        ${PCL_LIBRARIES})
  target_include_directories(peer_gicp SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(peer_gicp PRIVATE ${PCL_DEFINITIONS})
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    target_link_libraries(peer_gicp PRIVATE Open3D::Open3D)
    target_compile_definitions(peer_gicp PRIVATE RADIOMAP_PEER_OPEN3D=1)
  endif()
  set_source_files_properties(gicp_side_by_side.cpp PROPERTIES COMPILE_OPTIONS
                              "-Wno-array-bounds")
endif()

#   -DRADIOMAP_PEER_SCANCONTEXT=<irapkaist/scancontext checkout> -> peer_descriptor (descriptor speed + recall).
#   Its module includes two ROS headers it does not use (cv_bridge, pcl_conversions); empty stand-ins are
#   written into the build tree so that it compiles without ROS.
set(RADIOMAP_PEER_SCANCONTEXT "" CACHE PATH "checkout of irapkaist/scancontext for peer_descriptor (benchmarks/peers)")
if(RADIOMAP_PEER_SCANCONTEXT)
  set(_sc_dir ${RADIOMAP_PEER_SCANCONTEXT}/cpp/module/Scancontext)
  if(NOT EXISTS ${_sc_dir}/Scancontext.cpp)
    message(FATAL_ERROR "RADIOMAP_PEER_SCANCONTEXT: ${_sc_dir}/Scancontext.cpp not found")
  endif()
  set(_shim ${CMAKE_CURRENT_BINARY_DIR}/peer_shims)
  file(WRITE ${_shim}/cv_bridge/cv_bridge.h "#pragma once\n")
  file(WRITE ${_shim}/pcl_conversions/pcl_conversions.h "#pragma once\n")
  add_executable(peer_descriptor descriptor_side_by_side.cpp ${_sc_dir}/Scancontext.cpp)
  target_include_directories(peer_descriptor BEFORE PRIVATE ${_sc_dir} ${_shim})
  target_include_directories(peer_descriptor SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
  target_compile_definitions(peer_descriptor PRIVATE ${PCL_DEFINITIONS})
  target_link_libraries(peer_descriptor PRIVATE radiomap::reloc radiomap::eval nlohmann_json::nlohmann_json ${PCL_LIBRARIES}
                        opencv_core)
  set_source_files_properties(${_sc_dir}/Scancontext.cpp PROPERTIES COMPILE_OPTIONS "-w")
endif()
