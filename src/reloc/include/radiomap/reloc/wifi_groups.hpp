#pragma once
/// @file wifi_groups.hpp
/// Virtual APs of one radio, found in the radio map. An access point's radio commonly broadcasts several BSSIDs
/// (one per SSID: the public network, the staff one, a hidden one ...). They differ only in the lowest hex digit of
/// the MAC, share the channel, and every scan reports them at the same RSSI, give or take a dB. Counted as separate
/// APs they give one radio several times the weight of its neighbours in any fingerprint distance.
///
/// ApGrouping links two BSSIDs of the map's fingerprints when all of these hold:
/// - their MACs are equal except for the lowest 4 bits;
/// - they are reported on the same channel (a reading's channel; 0 = unknown counts as a channel);
/// - at least `min_scans` fingerprints heard both, and in at least `min_agree_fraction` of those their RSSIs
///   differ by at most `max_rssi_diff_db` (a radio's virtual APs are one transmitter).
/// Groups are the connected components of the links; each BSSID of a group is represented by the group's smallest
/// MAC. Distinct transmitters with consecutive MACs (a simulated site's, a batch of APs from one vendor) are not
/// linked: they stand in different places, so their RSSIs disagree, and usually on different channels.
///
/// Cost: O(sum over fingerprints of r^2) for r readings sharing a MAC prefix (a handful), then near-linear.
/// Thread safety: immutable after construction.
#include <cstddef>
#include <utility>
#include <vector>

#include "radiomap/types.hpp"

namespace radiomap::reloc {

struct ApGroupingConfig {
  bool enabled = true;              ///< false: every BSSID is its own AP
  double max_rssi_diff_db = 3.0;    ///< [dB] two readings of one radio in one scan differ by at most this ...
  double min_agree_fraction = 0.8;  ///< [-] ... in at least this fraction of the scans that heard both
  int min_scans = 3;                ///< [-] fingerprints that heard both, at least
};

/// What the grouping found.
struct ApGroupingResult {
  std::size_t bssids_seen = 0;     ///< distinct BSSIDs of the fingerprints
  std::size_t bssids_grouped = 0;  ///< BSSIDs that belong to a group of two or more
  std::size_t groups = 0;          ///< groups of two or more BSSIDs
};

class ApGrouping {
 public:
  /// No grouping (every BSSID represents itself).
  ApGrouping() = default;
  /// Learns the groups from the fingerprints' readings (nothing when !cfg.enabled). Throws UsageError on
  /// max_rssi_diff_db < 0, min_agree_fraction outside [0, 1] or min_scans < 1.
  ApGrouping(const std::vector<Fingerprint>& fingerprints, const ApGroupingConfig& cfg);

  /// The representative of `mac`: the smallest MAC of its group, or `mac` itself.
  Mac representative(Mac mac) const;
  const ApGroupingResult& result() const { return result_; }
  /// (BSSID, representative) for every grouped BSSID whose representative is another MAC, sorted by BSSID.
  const std::vector<std::pair<Mac, Mac>>& mapping() const { return mapping_; }

 private:
  std::vector<std::pair<Mac, Mac>> mapping_;
  ApGroupingResult result_;
};

}  // namespace radiomap::reloc
