// radiomap query (not yet available: registered by its issue).
#include "cli.hpp"

namespace radiomap::cli {
void register_query(CLI::App&, Registry&) {}
}  // namespace radiomap::cli
