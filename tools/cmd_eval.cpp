// radiomap eval (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_eval(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
