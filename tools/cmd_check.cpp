// radiomap check (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_check(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
