#include "log.hpp"

#include <algorithm>
#include <memory>
#include <mutex>

#include <spdlog/logger.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "nadir/report/common.hpp"

namespace nadir::app {

namespace {

// Keeps the text of every warning (and worse) for the JSON outputs, whatever the stderr level.
class WarningRecorder : public spdlog::sinks::base_sink<std::mutex> {
 public:
  std::vector<std::string> warnings() {
    std::lock_guard<std::mutex> lock(mutex_);
    return warnings_;
  }
  void forget() {
    std::lock_guard<std::mutex> lock(mutex_);
    warnings_.clear();
  }

 protected:
  void sink_it_(const spdlog::details::log_msg& msg) override {
    if (msg.level != spdlog::level::warn) return;
    std::string text(msg.payload.data(), msg.payload.size());
    if (std::find(warnings_.begin(), warnings_.end(), text) == warnings_.end())
      warnings_.push_back(std::move(text));
  }
  void flush_() override {}

 private:
  std::vector<std::string> warnings_;
};

struct Log {
  std::shared_ptr<spdlog::sinks::stderr_sink_mt> console = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  std::shared_ptr<WarningRecorder> recorder = std::make_shared<WarningRecorder>();
  std::shared_ptr<spdlog::logger> logger =
      std::make_shared<spdlog::logger>("nadir", spdlog::sinks_init_list{console, recorder});

  Log() {
    console->set_formatter(std::make_unique<spdlog::pattern_formatter>("%n: %l: %v"));
    console->set_level(spdlog::level::info);
    recorder->set_level(spdlog::level::warn);
    logger->set_level(spdlog::level::trace);  // each sink filters for itself
    logger->flush_on(spdlog::level::trace);   // a line is on stderr before the next output
    // The libraries' own debug lines (spdlog::debug in engine/ and sim/) take the same voice.
    spdlog::set_default_logger(logger);
  }
};

Log& the_log() {
  static Log log;
  return log;
}

constexpr const char* kLevels = "trace, debug, info, warning, error or off";

}  // namespace

void add_log_flags(CLI::App* cmd) {
  // Descriptions as const lvalues: CLI11 takes a non-const second argument for the flag's variable.
  static const std::string level_help =
      "Messages on stderr from this level up: trace, debug, info (default), warning, error, off";
  static const std::string verbose_help = "Print debug messages too (--log-level debug)";
  static const std::string quiet_help = "Print only warnings and errors on stderr (--log-level warning)";
  cmd->add_option("--log-level", level_help);
  cmd->add_flag("--verbose", verbose_help);
  if (CLI::Option* own = cmd->get_option_no_throw("--quiet"))  // the command's: no text report
    own->description(own->get_description() + "; only warnings and errors on stderr (--log-level warning)");
  else
    cmd->add_flag("--quiet", quiet_help);
}

void start_logging(const CLI::App& cmd) {
  Log& log = the_log();
  log.recorder->forget();
  spdlog::level::level_enum level = spdlog::level::info;
  const CLI::Option* chosen = cmd.get_option_no_throw("--log-level");
  if (chosen && chosen->count() > 0) {
    const std::string text = chosen->as<std::string>();
    level = spdlog::level::from_str(text);
    // from_str maps every unknown name to off; only "off" itself may mean off.
    if (level == spdlog::level::off && text != "off")
      throw CLI::ValidationError("--log-level", "'" + text + "' is not a level: use " + kLevels);
    if (level == spdlog::level::critical)
      throw CLI::ValidationError("--log-level", "'" + text + "' is not a level: use " + kLevels);
  }
  const CLI::Option* verbose = cmd.get_option_no_throw("--verbose");
  const CLI::Option* quiet = cmd.get_option_no_throw("--quiet");
  const int flags = (chosen && chosen->count() > 0) + (verbose && verbose->count() > 0) +
                    (quiet && quiet->count() > 0);
  if (flags > 1)
    throw CLI::ValidationError("--log-level", "give one of --log-level, --verbose and --quiet");
  if (verbose && verbose->count() > 0) level = spdlog::level::debug;
  // --quiet silences what is routine (notes, progress), never a warning: a warning says the
  // answer rests on something the user should know (a clipped window, a repaired table), and
  // scripts and cluster jobs run with --quiet. --log-level error hides warnings too.
  if (quiet && quiet->count() > 0) level = spdlog::level::warn;
  log.console->set_level(level);
}

void log_warning(const std::string& message) { the_log().logger->warn("{}", message); }
void log_info(const std::string& message) { the_log().logger->info("{}", message); }
void log_debug(const std::string& message) { the_log().logger->debug("{}", message); }

bool info_enabled() { return the_log().console->should_log(spdlog::level::info); }

std::vector<std::string> logged_warnings() { return the_log().recorder->warnings(); }

nlohmann::ordered_json with_logged_warnings(nlohmann::ordered_json j) {
  return report::with_warnings(std::move(j), logged_warnings());
}

}  // namespace nadir::app
