// radiomap build (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_build(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
