#pragma once
/// @file verify.hpp
/// `radiomap verify` and `radiomap info` on a published store.
#include <string>

#include "radiomap/maps/store.hpp"
#include "radiomap/progress.hpp"

namespace radiomap::maps {

struct VerifyResult {
  bool ok = false;
  std::size_t layers_checked = 0;  ///< layers whose checksum and content were checked before stopping
  std::string broken_layer;        ///< name of the first broken layer ("manifest" when the manifest is); "" if ok
  std::string broken_file;         ///< its file, relative to the store
  std::string problem;             ///< what is wrong with it
};

/// Recomputes the SHA-256 and size of every layer in the manifest (in manifest order), then loads every layer
/// with its own reader (TUM, CSV, .npy, PCD through PCL, OctoMap .bt through octomap) and checks the counts
/// against the manifest. Stops at the first broken layer. Never throws for a broken store (the result says);
/// throws InputError only when `dir` is not a directory.
VerifyResult verify_store(const std::string& dir, const ProgressFn& progress = {});

/// A human-readable multi-line summary of a store (versions, sessions, counts, layers, extractor, timing).
std::string describe_store(const Store& store);
/// The same as one JSON object (stable keys; see docs/store.md "info --json").
std::string describe_store_json(const Store& store);

}  // namespace radiomap::maps
