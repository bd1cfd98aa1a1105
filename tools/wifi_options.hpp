#pragma once
/// @file wifi_options.hpp
/// The Wi-Fi engine options shared by `radiomap query` and `radiomap eval` (argument parsing only): the
/// position estimate of the first Wi-Fi candidate and the virtual-AP grouping (docs/engine.md, "Wi-Fi").
#include <CLI/CLI.hpp>
#include <cstddef>
#include <string>

#include "radiomap/reloc/relocalizer.hpp"

namespace radiomap::cli {

struct WifiOptions {
  std::string position = "kernel";
  std::size_t position_k = 0;  ///< 0: the method's default (weighted-knn 3, kernel 25)
  double kernel_width = reloc::WifiPositionConfig{}.kernel_width;  ///< [-] the kernel's relative width
  bool no_ap_grouping = false;
};

/// Adds --wifi-position, --wifi-position-k, --wifi-kernel-width and --no-ap-grouping to `sub`.
void add_wifi_options(CLI::App* sub, WifiOptions& o);
/// Sets the engine's configuration from the options (UsageError on an unknown method).
void apply_wifi_options(const WifiOptions& o, reloc::RelocConfig& cfg);

}  // namespace radiomap::cli
