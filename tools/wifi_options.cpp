// The Wi-Fi engine options of `radiomap query` and `radiomap eval` (wifi_options.hpp).
#include "wifi_options.hpp"

namespace radiomap::cli {

void add_wifi_options(CLI::App* sub, WifiOptions& o) {
  sub->add_option("--wifi-position", o.position,
                  "Where Wi-Fi alone places the query (the Wi-Fi row's rank 1): kernel (a kernel-weighted mean of the "
                  "best matches), "
                  "weighted-knn (the plain weighted k-NN mean of the best k) or fingerprint (the best match's)")
      ->check(CLI::IsMember({"kernel", "weighted-knn", "fingerprint"}))
      ->capture_default_str();
  sub->add_option("--wifi-position-k", o.position_k,
                  "Matches the position estimate uses (default: weighted-knn 3, kernel 25)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1000}));
  sub->add_option("--wifi-kernel-width", o.kernel_width,
                  "The kernel position's relative width: a match weighs exp(-(d / d_best - 1) / width) (smaller: "
                  "closer to the best match alone)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sub->add_flag("--no-ap-grouping", o.no_ap_grouping,
                "Count every BSSID as its own AP (by default the virtual APs of one radio count once)");
}

void apply_wifi_options(const WifiOptions& o, reloc::RelocConfig& cfg) {
  cfg.wifi.grouping.enabled = !o.no_ap_grouping;
  cfg.wifi_position.method = reloc::wifi_position_method_from_string(o.position);
  cfg.wifi_position.kernel_width = o.kernel_width;
  if (o.position_k > 0) {
    cfg.wifi_position.knn_k = o.position_k;
    cfg.wifi_position.kernel_k = o.position_k;
  }
}

}  // namespace radiomap::cli
