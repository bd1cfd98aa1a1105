// radiomap: one command with git-style subcommands. This file only wires them and maps errors to exit codes.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <optional>

#include "cli.hpp"
#include "radiomap/error.hpp"
#include "radiomap/version.hpp"

namespace radiomap::cli {

void say(const std::string& message) { std::fprintf(stderr, "radiomap: %s\n", message.c_str()); }

ProgressFn stderr_progress(const Registry& reg) {
  if (reg.quiet) return {};
  struct State {
    std::chrono::steady_clock::time_point last;
    std::string stage;
    bool open_line = false;  // a TTY line that the next update rewrites
  };
  auto st = std::make_shared<State>();
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  return [st, tty](const std::string& stage, std::size_t done, std::size_t total) {
    const auto now = std::chrono::steady_clock::now();
    const bool finished = total > 0 && done >= total;
    if (stage == st->stage && !finished && now - st->last < std::chrono::milliseconds(tty ? 100 : 500)) return;
    char line[512];
    if (total > 0)
      std::snprintf(line, sizeof line, "[%s] %zu/%zu (%.0f%%)", stage.c_str(), done, total, 100.0 * done / total);
    else
      std::snprintf(line, sizeof line, "[%s] %zu", stage.c_str(), done);
    if (tty) {
      // One line per stage, rewritten in place ("\r" + clear to the end of the line); a new stage or the end of
      // one moves on to a fresh line.
      if (st->open_line && stage != st->stage) std::fputc('\n', stderr);
      std::fprintf(stderr, "\r%s\033[K", line);
      st->open_line = !finished;
      if (finished) std::fputc('\n', stderr);
    } else {
      std::fprintf(stderr, "%s\n", line);
    }
    std::fflush(stderr);
    st->last = now;
    st->stage = stage;
  };
}

namespace {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

std::string unknown_name_message(const std::string& what, const std::string& given,
                                 const std::vector<std::string>& valid) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& v : valid) {
    // A prefix ("rend") is the nearest of all; else the fewest edits.
    const std::size_t d = v.rfind(given, 0) == 0 ? 0 : edit_distance(given, v);
    if (d < best_d) {
      best_d = d;
      best = v;
    }
  }
  std::string msg = "unknown " + what + " '" + given + "'";
  if (!best.empty() && best_d <= std::max<std::size_t>(2, given.size() / 2)) msg += "; did you mean '" + best + "'?";
  msg += "\nvalid: ";
  for (std::size_t i = 0; i < valid.size(); ++i) msg += (i ? ", " : "") + valid[i];
  return msg;
}

}  // namespace radiomap::cli

namespace {

using namespace radiomap::cli;

/// Walks argv through the command tree before CLI11 parses it: at a level that has subcommands, the first word
/// that is not an option must name one of them. Returns the error message for the first word that does not (the
/// valid names and the nearest one), or nothing.
std::optional<std::string> check_subcommand_words(CLI::App& app, int argc, char** argv) {
  CLI::App* level = &app;
  std::string path = "radiomap";
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    const auto subs = level->get_subcommands([](const CLI::App*) { return true; });
    if (subs.empty()) return std::nullopt;  // a leaf command: CLI11 checks its arguments
    if (w == "--") return std::nullopt;
    if (!w.empty() && w[0] == '-') continue;  // an option of this level (the top level's are flags)
    std::vector<std::string> names;
    CLI::App* next = nullptr;
    for (CLI::App* s : subs) {
      names.push_back(s->get_name());
      if (s->check_name(w)) next = s;
    }
    if (!next) {
      const std::string what = level == &app ? "command" : path.substr(path.find(' ') + 1) + " kind";
      return unknown_name_message(what, w, names) + "\nrun '" + path + " --help' for what each does";
    }
    level = next;
    path += " " + w;
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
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
  app.add_flag("-q,--quiet", reg.quiet, "Nothing on stderr but errors (no progress, notes or library chatter)");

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

  bool wants_help = false;
  for (int i = 1; i < argc; ++i) {
    const std::string w = argv[i];
    wants_help |= w == "-h" || w == "--help" || w == "--help-all" || w == "--version";
  }
  if (!wants_help)
    if (const auto err = check_subcommand_words(app, argc, argv)) {
      say("error: " + *err);
      return kUsage;
    }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e) == 0 ? kOk : kUsage;
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    // The one error format: "radiomap: error: <what>", then where to read more.
    std::string where = "radiomap";
    for (CLI::App* a = &app;;) {
      const auto parsed = a->get_subcommands();
      if (parsed.empty()) break;
      a = parsed.front();
      where += " " + a->get_name();
    }
    say("error: " + std::string(e.what()) + "\nrun '" + where + " --help' for the options");
    return kUsage;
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
