// radiomap: one command with git-style subcommands. This file only wires them and maps errors to exit codes.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/version.hpp"

namespace radiomap::cli {

void say(const std::string& message) { std::fprintf(stderr, "radiomap: %s\n", message.c_str()); }

ProgressFn stderr_progress(const Registry& reg) {
  if (reg.quiet) return {};
  auto last = std::make_shared<std::chrono::steady_clock::time_point>();
  auto last_stage = std::make_shared<std::string>();
  return [last, last_stage](const std::string& stage, std::size_t done, std::size_t total) {
    const auto now = std::chrono::steady_clock::now();
    const bool finished = total > 0 && done >= total;
    if (stage == *last_stage && !finished && now - *last < std::chrono::milliseconds(500)) return;
    *last = now;
    *last_stage = stage;
    if (total > 0)
      std::fprintf(stderr, "[%s] %zu/%zu (%.0f%%)\n", stage.c_str(), done, total, 100.0 * done / total);
    else
      std::fprintf(stderr, "[%s] %zu\n", stage.c_str(), done);
  };
}

}  // namespace radiomap::cli

int main(int argc, char** argv) {
  using namespace radiomap::cli;
  CLI::App app{
      "radiomap: author LiDAR + Wi-Fi maps of GNSS-denied sites, render them off-screen, and check that a robot\n"
      "relocalizes in them (LiDAR place recognition loosely coupled with Wi-Fi fingerprinting).\n\n"
      "Typical session:\n"
      "  radiomap simulate examples/sites/corridors.json --out survey/     # or bring a real survey\n"
      "  radiomap build --trajectory survey/run0/trajectory_estimate.tum --scans survey/run0/lidar \\\n"
      "                 --wifi survey/run0/wifi.log --out corridors.store\n"
      "  radiomap query corridors.store --scan survey/run1/lidar/000100.pcd --wifi scan.log\n"
      "  radiomap check corridors.store --queries survey/run1 --thresholds thresholds.json --out ci/\n\n"
      "Exit codes: 0 success, 1 a check failed, 2 usage error, 3 bad input or I/O error, 4 internal error.\n"
      "Run 'radiomap <command> --help' for one command.",
      "radiomap"};
  app.set_version_flag("--version", std::string("radiomap ") + radiomap::kVersion);
  app.require_subcommand(1);
  app.fallthrough();
  Registry reg;
  app.add_flag("-q,--quiet", reg.quiet, "No progress messages on stderr");

  register_doctor(app, reg);
  register_simulate(app, reg);
  register_import(app, reg);
  register_build(app, reg);
  register_info(app, reg);
  register_verify(app, reg);
  register_export(app, reg);
  register_query(app, reg);
  register_eval(app, reg);
  register_render(app, reg);
  register_report(app, reg);
  register_check(app, reg);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }
  try {
    for (auto& c : reg.commands)
      if (c.app->parsed()) return c.run();
    say("no command given (see radiomap --help)");
    return kUsage;
  } catch (const radiomap::UsageError& e) {
    say(std::string("error: ") + e.what());
    return kUsage;
  } catch (const radiomap::InputError& e) {
    say(std::string("error: ") + e.what());
    return kBadInput;
  } catch (const radiomap::IoError& e) {
    say(std::string("error: ") + e.what());
    return kBadInput;
  } catch (const radiomap::Error& e) {
    say(std::string("error: ") + e.what());
    return kBadInput;
  } catch (const std::filesystem::filesystem_error& e) {
    // A file-system call failed (mkdir, link, copy on a full disk...): an I/O error naming the path, not a bug.
    say(std::string("error: ") + e.what());
    return kBadInput;
  } catch (const std::bad_alloc&) {
    // The machine, not the input: exit 3 like every other resource failure, and say what ran out.
    say("error: out of memory (the process could not allocate more; free memory or raise its limit, e.g. ulimit -v)");
    return kBadInput;
  } catch (const std::exception& e) {
    say(std::string("internal error: ") + e.what());
    return kInternal;
  }
}
