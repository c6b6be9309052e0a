#pragma once
// One voice for what nadir says besides its results: warnings, notes and debug lines go through
// spdlog's logger "nadir" to standard error, one line each, as "nadir: <level>: <message>"
// ("nadir: warning: …", "nadir: info: …", "nadir: debug: …"). Errors keep their own lines and
// exit codes (apps/errors.cpp); the progress line of bisect/compare/screen is drawn only at level
// info or below (apps/interrupt.hpp). Every command takes
//   --log-level trace|debug|info|warning|error|off   (default: info)
//   --verbose   the same as --log-level debug
//   --quiet     the same as --log-level warning (warnings and errors only, no progress line); a
//               command with a text report also leaves it out
// Every warning is kept whatever the level, so a command's JSON lists in "warnings" each warning
// it printed (or would have printed at a lower level, e.g. --log-level error).
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

namespace nadir::app {

/// Adds --log-level, --verbose and (unless the command has its own) --quiet to cmd.
void add_log_flags(CLI::App* cmd);

/// Sets the level from cmd's parsed flags and forgets earlier warnings; call once before the
/// command runs. Throws CLI::ValidationError naming the accepted levels for an unknown level.
void start_logging(const CLI::App& cmd);

void log_warning(const std::string& message);
void log_info(const std::string& message);
void log_debug(const std::string& message);

/// True when info lines are shown (the level is info, debug or trace).
bool info_enabled();

/// Every warning logged since start_logging, in order, each text once.
std::vector<std::string> logged_warnings();

/// j with each logged warning that is not already in j["warnings"] appended to it (the array is
/// created when missing): what every command's JSON goes through before it is written.
nlohmann::ordered_json with_logged_warnings(nlohmann::ordered_json j);

}  // namespace nadir::app
