#pragma once
// Maps the libraries' exception kinds onto the documented exit codes.
#include <functional>

namespace nadir::app {

/// Runs a subcommand, turning InputError (bad data) into exit 3 with its message on stderr,
/// a usage error into exit 2 and anything else into exit 4 ("internal error").
int run_guarded(const std::function<int()>& run);

}  // namespace nadir::app
