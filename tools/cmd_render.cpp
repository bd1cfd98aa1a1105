// radiomap render (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_render(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
