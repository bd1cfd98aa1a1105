// radiomap verify (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_verify(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
