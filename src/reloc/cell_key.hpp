#pragma once
// One key for a cell (ix, iy) of a horizontal grid, shared by the reloc module's sparse grids (FingerprintGrid,
// ColumnHeights). Private to src/reloc.
#include <cstdint>

namespace radiomap::reloc::detail {

/// ix x (a prime past 2^32) + iy: distinct for |ix|, |iy| < 2^31.
inline std::int64_t cell_key(std::int64_t ix, std::int64_t iy) { return ix * 4294967311LL + iy; }

}  // namespace radiomap::reloc::detail
