#pragma once
/// @file store_cache.hpp
/// Data derived from a store's layers, cached inside the store on first use (the renderer's free-space grid):
/// `STORE/cache/<kind>-<16 hex digits>.bin`. A cache entry is not a layer: the manifest does not list it, `verify`
/// ignores it, and a rebuild (`--force`, `--append`) publishes a new directory without it. Nothing here writes
/// anything else in the store.
///
/// Contract:
/// - The caller's key names everything the payload was computed from (e.g. the SHA-256 of the layers read, as the
///   manifest records them, and every parameter). The entry stores the whole key and a SHA-256 of the payload; a
///   read returns the payload only when the key is the same byte for byte and the payload's checksum matches, so
///   a damaged, truncated or foreign file is a miss (the caller computes again), never wrong data.
/// - Writes go to a temporary file in STORE/cache (unique per process and call) renamed onto the entry: a
///   concurrent reader sees no entry, the old one or the new one, never part of one; concurrent writers of one key
///   write the same bytes, the last rename wins. Readers take no lock.
/// - A cache is an optimisation: a store that cannot be written (read-only, a full disk) gives a reason string,
///   never an exception, and the caller goes on with what it computed.
#include <optional>
#include <string>
#include <string_view>

#include "radiomap/maps/store.hpp"

namespace radiomap::maps {

/// The path of the entry of `kind` ("free_space", ...) for `key`: STORE/cache/<kind>-<SHA-256(key)[0:16]>.bin.
std::string store_cache_path(const Store& store, const std::string& kind, const std::string& key);

/// The payload cached for exactly `key`, or nullopt (no entry, another key, a damaged file). Never throws for a
/// missing or bad file.
std::optional<std::string> read_store_cache(const Store& store, const std::string& kind, const std::string& key);

/// Caches `payload` for `key` (atomically, see above). Returns "" when written, else why not, e.g.
/// "STORE/cache: cannot create: read-only file system".
std::string write_store_cache(const Store& store, const std::string& kind, const std::string& key,
                              std::string_view payload);

/// The SHA-256 the manifest records for layer `name`, or "" when the store has no such layer.
std::string layer_sha256(const Store& store, const std::string& name);

}  // namespace radiomap::maps
