#pragma once
/// @file wifi.hpp
/// Method.md (B): Wi-Fi fingerprinting. A query scan is scored against every fingerprint of the radio map that
/// shares at least one AP with it (after the scorer's own AP selection); a fingerprint sharing none is not a
/// candidate. Two evaluation paths give the same scores and the same ranking:
/// - query(): the inverted index MAC -> fingerprints, cost proportional to the number of (AP, fingerprint) matches;
/// - query_dense(): the reference, every fingerprint in turn (the paper's O(K N^2) loop for "paper").
///
/// Scorers (a higher score is better; ties are broken by increasing fingerprint index):
/// - "paper": the paper's correlation (log2 argument clamped to >= 1, so that two 0 dBm readings do not give -inf).
/// Each scan keeps N APs (the N strongest by default; the paper's text, "drop
///   the strongest", as an option) and is padded to N with a pad AP of RSSI pad_dbm that matches nothing.
///   C_ij = log2(-S_t,i - S_k,j) when MAC_t,i == MAC_k,j (0 otherwise), H_k = sum_ij C_ij.
/// - "wknn": plain weighted k-NN baseline: score = -Euclidean distance in dBm over the union of the two scans'
///   APs, a missing AP read as missing_dbm.
/// - "sorensen": the Sorensen (Bray-Curtis) distance over the union in the "powed" representation
///   x = ((rssi - missing_dbm) / -missing_dbm)^e (Torres-Sospedra et al. 2015), a missing AP = 0; score = -d.
/// - "gaussian": soft overlap: sum over shared APs of exp(-(s_q - s_f)^2 / (2 sigma^2)), divided by the size of
///   the union of the two AP sets (a Jaccard index whose matches are weighted by RSSI agreement).
/// AP selection, before any scorer: readings weaker than min_rssi_dbm are ignored, and the virtual APs of one radio
/// (wifi_groups.hpp, learned from the fingerprints when the index is built) count as one AP, read at the strongest
/// of their readings, in the fingerprints and in the query alike.
/// Thread safety: a WifiIndex is immutable after construction; query() and query_dense() are thread-safe.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "radiomap/reloc/wifi_groups.hpp"
#include "radiomap/types.hpp"

namespace radiomap::reloc {

struct WifiConfig {
  std::string scorer = "sorensen";      ///< "paper", "wknn", "sorensen" or "gaussian" (chosen by measurement)
  int paper_n = 10;                     ///< [APs] N kept per scan by "paper"
  double paper_pad_dbm = -100.0;        ///< [dBm] pad value of "paper" (pads match nothing)
  bool paper_drop_strongest = false;    ///< "paper": the paper's literal rule (discard the strongest beyond N)
  double missing_dbm = -100.0;          ///< [dBm] RSSI read for an AP a scan did not hear (wknn, sorensen)
  double powed_exponent = 2.718281828;  ///< [-] exponent e of the powed representation (sorensen)
  double gaussian_sigma_db = 6.0;       ///< [dB] kernel width of "gaussian"
  int min_rssi_dbm = -127;              ///< [dBm] readings weaker than this are ignored (query and map)
  ApGroupingConfig grouping{};          ///< virtual APs of one radio counted once (wifi_groups.hpp)
};

/// One Wi-Fi candidate.
struct WifiMatch {
  std::size_t fingerprint = 0;  ///< index in the fingerprints the index was built from
  double score = 0.0;           ///< the scorer's value (higher = better)
  int shared_aps = 0;           ///< APs the query and the fingerprint share (after the scorer's AP selection)
};

/// Names of the scorers ("gaussian", "paper", "sorensen", "wknn").
std::vector<std::string> wifi_scorer_names();

class WifiIndex {
 public:
  /// Builds the inverted index. Throws UsageError for an unknown scorer or paper_n < 1.
  WifiIndex(std::vector<Fingerprint> fingerprints, const WifiConfig& cfg);

  const WifiConfig& config() const { return cfg_; }
  const std::vector<Fingerprint>& fingerprints() const { return fps_; }
  /// The virtual-AP groups learned from the fingerprints (none when cfg.grouping.enabled is false).
  const ApGrouping& grouping() const { return grouping_; }

  /// The top-k candidates through the inverted index (sorted by decreasing score, then increasing index).
  std::vector<WifiMatch> query(const WifiScan& scan, std::size_t k) const;
  /// The same through the dense loop over every fingerprint (the reference; the paper's cost).
  std::vector<WifiMatch> query_dense(const WifiScan& scan, std::size_t k) const;

 private:
  struct Ap {
    Mac mac;
    double rssi;
  };
  std::vector<Ap> select(const std::vector<ApReading>& readings) const;
  double dense_score(const std::vector<Ap>& q, const std::vector<Ap>& f, int& shared) const;

  WifiConfig cfg_;
  int kind_ = 0;
  ApGrouping grouping_;
  std::vector<Fingerprint> fps_;
  std::vector<std::vector<Ap>> fp_aps_;  ///< per fingerprint: the selected APs, sorted by MAC
  std::vector<double> fp_total_;         ///< per fingerprint: scorer-specific sum over its own APs
  struct Posting {
    std::size_t fingerprint;
    double rssi;
  };
  std::vector<Mac> macs_;                       ///< sorted unique MACs
  std::vector<std::vector<Posting>> postings_;  ///< aligned with macs_, fingerprints in increasing order
};

/// Weighted k-NN position estimate: the mean of the positions of the first min(k, size) matches, weighted by
/// 1 / (1e-6 + d) with d = -score for the distance scorers (wknn, sorensen) and d = 1 / score for the similarity
/// scorers (paper, gaussian). std::nullopt when there is no match.
std::optional<Eigen::Vector3d> weighted_position(const std::vector<WifiMatch>& matches,
                                                 const std::vector<Fingerprint>& fingerprints, std::size_t k,
                                                 const std::string& scorer);

}  // namespace radiomap::reloc
