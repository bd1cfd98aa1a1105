// radiomap simulate (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_simulate(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
