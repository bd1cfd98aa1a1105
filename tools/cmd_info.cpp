// radiomap info (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_info(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
