#pragma once
// Long commands (bisect, compare, screen) stop cleanly on SIGINT/SIGTERM: the handler only sets a
// flag that the engine polls between rounds; the command then writes what it has and exits 130.
// Also the progress line they draw on a terminal.
#include <atomic>
#include <string>

#include "log.hpp"

namespace nadir::app {

/// Installs the SIGINT/SIGTERM handler for its lifetime (then restores the default).
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  /// Set once a signal arrived.
  const std::atomic<bool>* flag() const;
};

/// A progress line on stderr, redrawn in place ("\r"), only when `enabled` (a terminal) and the
/// log level shows info lines (not with --quiet or --log-level warning; apps/log.hpp).
class ProgressLine {
 public:
  ProgressLine(bool enabled, int clear_width) : enabled_(enabled && info_enabled()), width_(clear_width) {}
  ~ProgressLine() { clear(); }
  bool enabled() const { return enabled_; }
  /// Redraws the line with `text` (after blanking it when `blank_first`).
  void show(const std::string& text, bool blank_first = false);
  /// Blanks the line (once; also done by the destructor).
  void clear();

 private:
  bool enabled_;
  int width_;
  bool cleared_ = false;
};

/// "[#####     ] 12/100  μ̂ = 0.8051708   ": the bar of a bisection.
std::string bisect_bar(long done, long total, double mu_hat);

}  // namespace nadir::app
