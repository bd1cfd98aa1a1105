// Engine build information.
#include "radiomap/reloc/engine.hpp"

namespace radiomap::reloc {

bool engine_has_store_binding() {
#ifdef RADIOMAP_HAVE_STORE
  return true;
#else
  return false;
#endif
}

}  // namespace radiomap::reloc
