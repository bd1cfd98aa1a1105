// radiomap info: summary of a map store. Argument parsing only.
#include <cstdio>
#include <memory>

#include "cli.hpp"
#include "radiomap/maps/store.hpp"
#include "radiomap/maps/verify.hpp"

namespace radiomap::cli {

void register_info(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("info", "Summarise a map store: versions, sessions, counts, layers, timing.");
  auto store = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  sub->add_option("store", *store, "The store directory")->required();
  sub->add_flag("--json", *json, "One JSON object instead of text");
  reg.add(sub, [store, json]() {
    const auto s = maps::Store::open(*store);
    const std::string text = *json ? maps::describe_store_json(s) + "\n" : maps::describe_store(s);
    std::fwrite(text.data(), 1, text.size(), stdout);
    return kOk;
  });
}

}  // namespace radiomap::cli
