// nadir — entry point: one binary with subcommands, like git.
#include <cstdio>
#include <exception>
#include <iostream>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "output.hpp"
#include "errors.hpp"
#include "log.hpp"
#include "nadir/version.hpp"

namespace nadir::app {
namespace {
std::vector<std::string>& stored_command_line() {
  static std::vector<std::string> args;
  return args;
}

// CLI11 words a repeated one-value flag (`--mu 0.1 --mu 0.2`) as "--mu: At Most 1 required but
// received 2"; say it as nadir's other repeated-input errors do (`--set X` twice, a shard twice).
// Every other parse error keeps CLI11's own message.
std::string failure_message(const CLI::App* app, const CLI::Error& e) {
  static const std::regex at_most_one(R"(^(\S+): At Most 1 required but received (\d+)$)");
  const std::string what = e.what();
  std::smatch m;
  if (std::regex_match(what, m, at_most_one))
    return m[1].str() + ": takes one value but was given " + m[2].str() +
           " (is the flag repeated?): give it once\nRun with --help for more information.\n";
  return shown_message(CLI::FailureMessage::simple(app, e));  // a huge quoted value stays readable
}

// An empty value (`--json ''`, `--case=`, a stray '') is never a path, number or list: CLI11
// would take it as "flag not given" for a string (`--json ''` wrote no JSON and exited 0) or as an
// invisible unexpected argument. Refused here, before parsing, with the flag named.
std::optional<std::string> empty_value_message(const std::vector<std::string>& args) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.empty()) {
      if (i > 0 && args[i - 1].size() > 1 && args[i - 1][0] == '-')
        return "an empty argument ('') after " + args[i - 1] + ": give " + args[i - 1] +
               " a value, or leave the flag out for its default";
      return "argument " + std::to_string(i + 1) + " is empty (''): remove it";
    }
    if (a.rfind("--", 0) == 0 && a.size() > 3 && a.find('=') == a.size() - 1)
      return a + ": the value is empty: give a value, or leave the flag out for its default";
  }
  return std::nullopt;
}
}  // namespace
const std::vector<std::string>& raw_arguments() { return stored_command_line(); }
void set_raw_arguments(std::vector<std::string> args) { stored_command_line() = std::move(args); }
}  // namespace nadir::app

int main(int argc, char** argv) {
  using namespace nadir::app;
  set_command_line(argc, argv);
  set_raw_arguments(std::vector<std::string>(argv + 1, argv + argc));
  CLI::App app{
      "nadir: how large a disturbance can this power system take while its frequency still "
      "meets the grid code?"};
  app.require_subcommand(0, 1);
  app.failure_message(failure_message);
  bool show_version = false;
  app.add_flag("--version", show_version, "Print the version and git commit, then exit");

  std::vector<std::pair<CLI::App*, Runner>> commands;
  auto add = [&](Runner r) { commands.emplace_back(app.get_subcommands({}).back(), std::move(r)); };
  add(add_case_command(app));
  add(add_simulate_command(app));
  add(add_bisect_command(app));
  add(add_risk_command(app));
  add(add_stl_command(app));
  add(add_compare_command(app));
  add(add_worst_command(app));
  add(add_screen_command(app));
  add(add_merge_command(app));
  for (auto& [sub, run] : commands) add_log_flags(sub);  // --log-level, --verbose, --quiet

  if (const auto empty = empty_value_message(raw_arguments())) {
    std::cerr << "nadir: usage error: " << *empty << "\nRun with --help for more information.\n";
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }
  if (show_version) {
    std::cout << "nadir " << nadir::kVersion << " (git " << nadir::kGitCommit << ")\n";
    return kExitOk;
  }
  for (auto& [sub, run] : commands) {
    if (sub->parsed()) {
      return run_guarded([&, sub = sub, run = run] {
        start_logging(*sub);
        log_debug("nadir " + std::string(nadir::kVersion) + " (git " + nadir::kGitCommit + "): " + sub->get_name());
        return run();
      });
    }
  }
  std::cout << app.help();
  return kExitUsage;
}
