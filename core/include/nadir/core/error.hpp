#pragma once
// The one error type of nadir's libraries. Bad input (a case file, a sidecar, a spec, a signal or
// scenario file, an option that breaks a rule, an output path that is refused) throws an
// InputError with an actionable message: the file and line (or JSON path) for data files, a caret
// under the offending token for STL, the field, the value, the rule and a hint for options
// (require(), nadir/core/require.hpp). Expected outcomes of a computation (a diverging scenario,
// a CVODE failure on one scenario, infeasible at μ = 0) are status values of the Summaries, never
// exceptions.
//
// A caller that handles bad input catches core::InputError once and reads kind() for what to do
// with it (the CLI: exit code 2 for kUsage, 3 otherwise; no error report into a refused path).
// The libraries' own names (stl::InputError, sim::InputError, engine::InputError, and the
// special cases engine::OptionError, sim::OutputPathError, sim::NoEquilibriumError) derive from
// it: they say where the problem was found, for the few callers that must tell a bad file from a
// bad option (the screen turns a case its settings broke into a row's status).
#include <atomic>
#include <stdexcept>
#include <string>

namespace nadir::core {

class InputError : public std::runtime_error {
 public:
  enum class Kind {
    kBadInput,    ///< a file or a value that cannot be used (CLI exit code 3)
    kUsage,       ///< an option value outside its documented range (CLI exit code 2)
    kOutputPath,  ///< an output path that is refused: nothing may be written there (exit code 3)
  };
  explicit InputError(const std::string& what, Kind kind = Kind::kBadInput)
      : std::runtime_error(what), kind_(kind) {}
  Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

/// A stop flag (SIGINT/SIGTERM in the CLI, KeyboardInterrupt in Python) ended a computation that
/// has no partial answer of its own to return (a certificate, a falsifier, a scenario file being
/// written, a probe of the integrator choice). Callers that own the flag catch it and report the
/// documented interrupted status (CLI exit code 130); it is never bad input.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted by a stop request (SIGINT/SIGTERM)") {}
};

/// Throws Interrupted when `stop` is set. Long loops call it every ~10⁴ elementary steps (well
/// under the ~100 ms of work the interruption promise allows).
inline void throw_if_stopped(const std::atomic<bool>* stop) {
  if (stop != nullptr && stop->load(std::memory_order_relaxed)) throw Interrupted();
}

}  // namespace nadir::core
