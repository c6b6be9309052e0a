#pragma once
// Maps the libraries' exception kinds onto the documented exit codes.
#include <functional>
#include <string>
#include <string_view>

namespace nadir::app {

/// Runs a subcommand, turning InputError (bad data) into exit 3 with its message on stderr,
/// a usage error into exit 2 and anything else into exit 4 ("internal error").
int run_guarded(const std::function<int()>& run);

/// An error message as shown (stderr and the --json error report): every line longer than
/// kMaxMessageLine bytes keeps its start and end around "… [N bytes omitted] …", cut at UTF-8
/// character boundaries, so that a quoted 1 MB token cannot flood a terminal or a log.
inline constexpr std::size_t kMaxMessageLine = 2000;
std::string shown_message(std::string_view what);

}  // namespace nadir::app
