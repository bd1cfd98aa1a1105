// radiomap verify: recompute every checksum and load every layer. Argument parsing only.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/maps/verify.hpp"

namespace radiomap::cli {

void register_verify(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("verify",
                                 "Check a map store: recompute the SHA-256 of every layer, load every layer with its "
                                 "reader, check the counts. Exit 1 naming the first broken layer.");
  auto store = std::make_shared<std::string>();
  sub->add_option("store", *store, "The store directory")->required();
  reg.add(sub, [store, &reg]() {
    const auto r = maps::verify_store(*store, stderr_progress(reg));
    if (r.ok) {
      std::printf("%s: ok (%zu layers verified)\n", store->c_str(), r.layers_checked);
      return kOk;
    }
    std::printf("%s: broken layer '%s' (%s): %s\n", store->c_str(), r.broken_layer.c_str(), r.broken_file.c_str(),
                r.problem.c_str());
    say("verify failed: layer '" + r.broken_layer + "' (" + r.broken_file + "): " + r.problem);
    return kCheckFailed;
  });
}

}  // namespace radiomap::cli
