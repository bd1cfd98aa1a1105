# The fuzz targets (fuzz/fuzz_<name>.cpp), one per reader. Shared by fuzz/CMakeLists.txt (which builds them) and
# tests/fuzz/CMakeLists.txt (which gives each a smoke run in `make test`).
set(RADIOMAP_FUZZ_TARGETS
  tum kitti_poses pcd kitti_bin ply esp32_log wigle_csv ilc
  site_json build_config thresholds eval_json
  manifest store_keyframes store_fingerprints store_aps store_descriptors store_octomap)
