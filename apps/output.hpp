#pragma once
// Writing results: atomically (temporary file + rename, so a crash never leaves a half file in
// place of a good one), with "-" meaning standard output; JSON numbers that may be non-finite.
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

namespace nadir::app {

/// Writes text to path ("-" = stdout) via path.tmp.<pid> and rename. Throws sim::InputError
/// naming the path when it cannot be written.
void write_text_atomic(const std::string& path, const std::string& text);

/// A JSON number, or the strings "inf" / "-inf" / "nan" for non-finite values.
nlohmann::ordered_json json_number(double x);

/// Pretty JSON text (2-space indent) with a trailing newline.
std::string json_text(const nlohmann::ordered_json& j);

/// Runs a command; when it throws and json_path is set, first writes
/// {"command", "status": "usage_error" | "bad_input" | "internal_error", "error"} there, so a
/// caller that asked for JSON always gets a file with a status, then rethrows (the exit code and
/// the message on stderr stay those of run_guarded).
int with_json_on_error(const char* command, const std::string& json_path, const std::function<int()>& run);

}  // namespace nadir::app
