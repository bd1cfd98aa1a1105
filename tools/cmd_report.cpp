// radiomap report (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_report(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
