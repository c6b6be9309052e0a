#pragma once
// Writing results: atomically (temporary file + rename, so a crash never leaves a half file in
// place of a good one), with "-" meaning standard output; warnings through apps/log.hpp.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "nadir/engine/problem.hpp"
#include "nadir/report/html.hpp"
#include "log.hpp"

namespace nadir::app {

/// Writes text to path ("-" = stdout) with sim::write_output (nadir/sim/output_file.hpp: regular
/// files via a temporary file and rename, devices and pipes in place, every write checked).
/// Throws sim::InputError naming the path when it cannot be written.
void write_text_atomic(const std::string& path, const std::string& text);

/// Refuses (sim::InputError, exit 3) an output `flag` = `path` of up to `max_bytes` bytes when
/// the file system of a regular file's folder has less free space (devices and pipes: no check).
/// Called before the work, so a run is not spent on an output that cannot be written.
void check_free_space(const std::string& flag, const std::string& path, long long max_bytes);

/// Remembers the process's command line (main() calls this first) for the reports' "reproduce".
void set_command_line(int argc, const char* const* argv);
/// The command line and the digests of the files the problem reads, for an HTML report.
report::Invocation invocation(const engine::ProblemOptions& options);

/// Checks every output path before the work starts (sim::check_outputs): the (flag, path) pairs
/// of `outputs` must be writable, none may be one of the problem's input files (--case, --dyn,
/// --spec, --scenarios-file, --validate-file, --profile; `problem` may be null) or of `inputs`, and no two may
/// be the same file. Throws sim::OutputPathError (exit 3) naming the flag.
void check_outputs_first(const std::vector<std::pair<std::string, std::string>>& outputs,
                         const engine::ProblemOptions* problem,
                         std::vector<std::pair<std::string, std::string>> inputs = {});

/// Logs each warning (apps/log.hpp: "nadir: warning: …" on stderr, and kept for the JSON).
void print_warnings(const std::vector<std::string>& warnings);

/// Runs a command; when it throws and json_path is set, first writes
/// {"command", "status": "usage_error" | "bad_input" | "internal_error", "error", "warnings"} there, so a
/// caller that asked for JSON always gets a file with a status, then rethrows (the exit code and
/// the message on stderr stay those of run_guarded).
int with_json_on_error(const char* command, const std::string& json_path, const std::function<int()>& run);

}  // namespace nadir::app
