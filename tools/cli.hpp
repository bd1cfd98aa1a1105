#pragma once
/// @file cli.hpp
/// Shared plumbing of the `radiomap` subcommands. Each subcommand lives in tools/cmd_<name>.cpp and registers
/// itself with register_<name>(); its runner returns the process exit code.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "exit_codes.hpp"
#include "radiomap/progress.hpp"

namespace radiomap::cli {

struct Registry {
  struct Entry {
    CLI::App* app;
    std::function<int()> run;
  };
  std::vector<Entry> commands;
  bool quiet = false;  ///< --quiet: no progress on stderr
  void add(CLI::App* app, std::function<int()> run) { commands.push_back({app, std::move(run)}); }
};

/// A ProgressFn that prints "[stage] done/total" lines on stderr (throttled), or nothing when quiet.
ProgressFn stderr_progress(const Registry& reg);
/// Prints a one-line message on stderr prefixed with "radiomap: ".
void say(const std::string& message);
/// "unknown <what> '<given>'; did you mean '<nearest>'?\nvalid: a, b, c" (the nearest by prefix, else by edit
/// distance, offered only when it is close).
std::string unknown_name_message(const std::string& what, const std::string& given,
                                 const std::vector<std::string>& valid);

void register_doctor(CLI::App& app, Registry& reg);
void register_simulate(CLI::App& app, Registry& reg);
void register_build(CLI::App& app, Registry& reg);
void register_info(CLI::App& app, Registry& reg);
void register_verify(CLI::App& app, Registry& reg);
void register_export(CLI::App& app, Registry& reg);
void register_query(CLI::App& app, Registry& reg);
void register_eval(CLI::App& app, Registry& reg);
void register_render(CLI::App& app, Registry& reg);
void register_report(CLI::App& app, Registry& reg);
void register_check(CLI::App& app, Registry& reg);
void register_import(CLI::App& app, Registry& reg);
/// `import` kinds (cmd_import_<kind>.cpp), registered under `import` by register_import().
void register_import_ilc(CLI::App& import, Registry& reg);
void register_import_lidar2d(CLI::App& import, Registry& reg);

}  // namespace radiomap::cli
