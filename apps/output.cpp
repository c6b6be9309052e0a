#include "output.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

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

namespace {
std::string& command_line_store() {
  static std::string line;
  return line;
}
}  // namespace

void set_command_line(int argc, const char* const* argv) { command_line_store() = report::shell_command_line(argc, argv); }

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
    j["error"] = what;
    j = with_logged_warnings(std::move(j));  // what was said before the error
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
  } catch (const std::exception& e) {
    write("internal_error", e.what());
    throw;
  }
}

}  // namespace nadir::app
