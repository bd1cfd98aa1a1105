#pragma once
/// @file engine.hpp
/// Umbrella header of the relocalization engine (method.md A-D). Include the stage headers directly when only
/// one stage is needed.
#include "radiomap/reloc/extractors.hpp"

namespace radiomap::reloc {

/// True when this build of radiomap_reloc has the parts bound to maps::Store (pipeline, evaluation).
bool engine_has_store_binding();

}  // namespace radiomap::reloc
