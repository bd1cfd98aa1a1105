// radiomap verify: recompute every checksum and load every layer. Argument parsing only.
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "radiomap/maps/verify.hpp"

namespace radiomap::cli {

void register_verify(CLI::App& app, Registry& reg) {
  auto* sub = app.add_subcommand("verify",
                                 "Check a map store: recompute the SHA-256 of every layer, load every layer with its "
                                 "reader, check the counts. Exit 1 naming the first broken layer.");
  auto store = std::make_shared<std::string>();
  sub->add_option("store", *store, "The store directory")->required();
  auto json = std::make_shared<bool>(false);
  sub->add_flag("--json", *json,
                "Print the result as JSON on stdout: {\"store\", \"ok\", \"layers_checked\", \"broken_layer\", "
                "\"broken_file\", \"problem\"}");
  reg.add(sub, [store, json, &reg]() {
    const auto r = maps::verify_store(*store, stderr_progress(reg));
    if (*json) {
      nlohmann::ordered_json j;
      j["store"] = *store;
      j["ok"] = r.ok;
      j["layers_checked"] = r.layers_checked;
      j["broken_layer"] = r.ok ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.broken_layer);
      j["broken_file"] = r.ok ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.broken_file);
      j["problem"] = r.ok ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(r.problem);
      std::printf("%s\n", j.dump(2).c_str());
      if (!r.ok) say("verify failed: layer '" + r.broken_layer + "' (" + r.broken_file + "): " + r.problem);
      return r.ok ? kOk : kCheckFailed;
    }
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
