#pragma once
// Internal to radiomap_maps: the last stage of build_store(), the store writer. Every layer goes into a temporary
// sibling directory ".NAME.tmp-PID"; publish() makes it the store by an atomic rename (an existing store is
// swapped with renameat2(RENAME_EXCHANGE)). Until then nothing at the store's path changes, and the temporary is
// removed when the writer is destroyed unpublished (any throw). Temporaries of killed builds are removed first.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "manifest.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/progress.hpp"

namespace radiomap::maps::detail {

class StoreWriter {
 public:
  /// Creates the temporary directory next to `out` (and `out`'s parent if needed).
  explicit StoreWriter(const std::filesystem::path& out);
  ~StoreWriter();
  StoreWriter(const StoreWriter&) = delete;
  StoreWriter& operator=(const StoreWriter&) = delete;

  /// `file` (relative to the store) in the temporary directory.
  std::string path(const std::string& file) const;
  /// Hard-links (else copies) the previous version's immutable layers: trajectories and keyframe clouds.
  void carry_layers(const Store& previous);
  /// Records a layer written at path(file); its checksum is computed by checksum_layers().
  void add_layer(const std::string& name, const std::string& file);
  /// SHA-256 of every new layer; then all layers in manifest order: trajectories, keyframe clouds (by file), the
  /// others as added.
  void checksum_layers(const ProgressFn& progress);
  const std::vector<LayerInfo>& layers() const { return layers_; }
  /// manifest.json with `manifest.layers` = layers().
  void write_manifest(Manifest manifest);
  /// fsync of every file and directory of the temporary store (a full disk reported only at write-back shows here).
  void sync();
  /// Publishes the store at `out` (atomic), then fsyncs the parent directory (the rename itself); the writer is
  /// done. Returns a note when that last fsync failed (the store is published, the rename maybe not yet durable).
  std::string publish();

 private:
  std::filesystem::path out_, tmp_;
  bool published_ = false;
  std::vector<LayerInfo> layers_;
  std::vector<std::pair<std::string, std::string>> new_layers_;  ///< (name, file) awaiting checksums
};

}  // namespace radiomap::maps::detail
