// radiomap export (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_export(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
