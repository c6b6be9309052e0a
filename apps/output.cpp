#include "output.hpp"

#include "errors.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include <sys/stat.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "nadir/core/error.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/output_file.hpp"
#include "nadir/stl/error.hpp"
#include "log.hpp"

namespace nadir::app {

void write_text_atomic(const std::string& path, const std::string& text) {
  sim::write_output(path, text, "");
}

void check_free_space(const std::string& flag, const std::string& path, long long max_bytes) {
  if (path.empty()) return;
  const sim::OutputTarget target = sim::resolve_output(path, flag);
  if (target.kind != sim::OutputKind::kAtomic) return;
  const long long free = sim::free_bytes_for(target);
  if (free >= 0 && max_bytes > free)
    throw sim::InputError(flag + " '" + path + "': the file may hold up to " + std::to_string(max_bytes) +
                          " bytes but its file system has " + std::to_string(free) +
                          " bytes free; free space, write it elsewhere, or use a shorter --horizon or a larger --dt");
}

namespace {
std::string& command_line_store() {
  static std::string line;
  return line;
}
std::vector<std::string>& arguments_store() {
  static std::vector<std::string> args;
  return args;
}

// The argument of the command line, other than the --json value itself, that names the same file
// as `json_path` (an input such as --case, --spec or --profile, or another output), or "". An
// error can stop a command before check_outputs_first() has compared its outputs with its inputs
// (a malformed --set, a bus named twice); the error report must not overwrite an input then.
std::string argument_naming(const std::string& json_path) {
  struct stat target {};
  if (json_path.empty() || json_path == "-" || ::stat(json_path.c_str(), &target) != 0) return "";
  if (!S_ISREG(target.st_mode)) return "";  // devices and pipes are written in place, never replaced
  const auto& args = arguments_store();
  for (std::size_t i = 1; i < args.size(); ++i) {
    if (args[i] == "--json") {
      ++i;  // its value
      continue;
    }
    std::string value = args[i];
    if (value.rfind("--json=", 0) == 0) continue;
    if (value.rfind("--", 0) == 0 && value.find('=') != std::string::npos) value = value.substr(value.find('=') + 1);
    struct stat st {};
    if (::stat(value.c_str(), &st) == 0 && st.st_dev == target.st_dev && st.st_ino == target.st_ino)
      return args[i];
  }
  return "";
}
}  // namespace

void set_command_line(int argc, const char* const* argv) {
  command_line_store() = report::shell_command_line(argc, argv);
  arguments_store().assign(argv, argv + argc);
}

report::Invocation invocation(const engine::ProblemOptions& options) {
  return report::Invocation{command_line_store(), report::input_digests(options)};
}

void check_outputs_first(const std::vector<std::pair<std::string, std::string>>& outputs,
                         const engine::ProblemOptions* problem,
                         std::vector<std::pair<std::string, std::string>> inputs) {
  if (problem) {
    inputs.emplace_back("--case", problem->case_name);  // a built-in name is no file: skipped
    inputs.emplace_back("--dyn", problem->sidecar);
    inputs.emplace_back("--spec", problem->spec);
    inputs.emplace_back("--scenarios-file", problem->scenarios_file);
    inputs.emplace_back("--validate-file", problem->validation_file);
    inputs.emplace_back("--profile", problem->profile);  // a profile FILE.csv (a name is no file)
  }
  sim::check_outputs(outputs, inputs);
}

void print_warnings(const std::vector<std::string>& warnings) {
  for (const auto& w : warnings) log_warning(w);
}

int with_json_on_error(const char* command, const std::string& json_path, const std::function<int()>& run) {
  auto write = [&](const char* status, const char* what) {
    if (json_path.empty()) return;
    nlohmann::ordered_json j;
    j["command"] = command;
    j["status"] = status;
    j["error"] = shown_message(what);
    j = with_logged_warnings(std::move(j));  // what was said before the error
    if (const std::string other = argument_naming(json_path); !other.empty()) {
      log_warning("the error report is not written to --json '" + json_path + "': it is the file of the argument '" +
                  other + "' too, and an output never overwrites an input");
      return;
    }
    try {
      write_text_atomic(json_path, j.dump(2) + "\n");
    } catch (const std::exception&) {
      // The original error is the one to report; an unwritable JSON path adds nothing.
    }
  };
  try {
    return run();
  } catch (const CLI::Error& e) {
    write("usage_error", e.what());
    throw;
  } catch (const core::InputError& e) {  // every library's bad input (nadir/core/error.hpp)
    using Kind = core::InputError::Kind;
    // A refused output path gets nothing written into it, not even this report.
    if (e.kind() != Kind::kOutputPath) write(e.kind() == Kind::kUsage ? "usage_error" : "bad_input", e.what());
    throw;
  } catch (const core::Interrupted& e) {  // SIGINT/SIGTERM before the command had an answer
    write("interrupted", e.what());
    throw;
  } catch (const std::exception& e) {
    write("internal_error", e.what());
    throw;
  }
}

}  // namespace nadir::app
