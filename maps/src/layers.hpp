#pragma once
// The store's own layer formats (docs/store.md): keyframes.csv, fingerprints.csv, aps.csv, descriptors.npy,
// plus the atomic-publish helpers. Internal to radiomap_maps.
#include <string>
#include <vector>

#include "radiomap/descriptor.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/types.hpp"

namespace radiomap::maps::detail {

/// Shortest decimal text that reads back to the same double (std::to_chars).
std::string fmt(double v);

void write_keyframes_csv(const std::string& path, const std::vector<Keyframe>& keyframes);
std::vector<Keyframe> read_keyframes_csv(const std::string& path);

void write_fingerprints_csv(const std::string& path, const std::vector<Fingerprint>& fingerprints);
std::vector<Fingerprint> read_fingerprints_csv(const std::string& path);

void write_aps_csv(const std::string& path, const std::vector<ApInfo>& aps);
std::vector<ApInfo> read_aps_csv(const std::string& path);

/// NumPy .npy v1.0, '<f4', shape (n, 128): columns 0..63 = q, 64..127 = w.
void write_descriptors_npy(const std::string& path, const std::vector<Descriptor>& descriptors);
std::vector<Descriptor> read_descriptors_npy(const std::string& path);

/// Whether every descriptor has a code (a two-stage extractor's second-stage data) of one non-zero length.
bool all_codes(const std::vector<Descriptor>& descriptors);
/// NumPy .npy v1.0, '<f4', shape (n, m): row i = descriptor i's code (the optional `descriptor_codes` layer).
/// Throws UsageError unless all_codes(descriptors).
void write_descriptor_codes_npy(const std::string& path, const std::vector<Descriptor>& descriptors);
/// The codes, one row per keyframe (checked finite). Throws InputError naming the file.
std::vector<std::vector<float>> read_descriptor_codes_npy(const std::string& path);

/// Writes `text` to `path` (binary). Throws IoError.
void write_text_file(const std::string& path, const std::string& text);

}  // namespace radiomap::maps::detail
