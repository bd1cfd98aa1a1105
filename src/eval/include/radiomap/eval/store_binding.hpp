#pragma once
/// @file store_binding.hpp
/// The one place where the store (maps::Store) meets the engine (reloc::MapData): the relocalizer itself is
/// store-free.
#include <string>

#include "radiomap/reloc/relocalizer.hpp"

namespace radiomap::maps {
class Store;
}

namespace radiomap::eval {

struct BindOptions {
  /// Make the map cloud stamped (reloc::MapData::map_cloud_stamps), for queries against the map as it was before
  /// a time (the self-query protocols): the union of the keyframe clouds in the map frame, each point stamped
  /// with its keyframe's stamp, instead of the store's map cloud (which has no stamps). Loads every keyframe cloud.
  bool stamped_map_cloud = false;
};

/// The engine's plain map data from a store (keyframe poses and stamps, descriptors, extractor, fingerprints, map
/// cloud). With a non-empty `extractor_name`, the keyframe descriptors are recomputed from the store's keyframe
/// clouds with that extractor (to compare extractors on one store); otherwise the store's descriptors are used,
/// except for a two-stage extractor (Scan Context), whose full codes the store does not hold: recomputed as well.
reloc::MapData map_data_from_store(const maps::Store& store, const std::string& extractor_name = "",
                                   const std::string& extractor_params_json = "", const BindOptions& options = {});

}  // namespace radiomap::eval
