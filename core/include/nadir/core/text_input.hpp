#pragma once
// The whole of one text input — a case, sidecar, PSS/E file, spec, signal, profile, points or
// screen table, a shard file, a scenario CSV — read with bounds, so that no path can make a reader
// exhaust memory: /dev/zero, /dev/urandom, a binary or UTF-16 file, or an endless pipe is refused
// with the file named, within one chunk of the first NUL byte or of the size limit.
#include <cstddef>
#include <istream>
#include <string>
#include <string_view>

namespace nadir::core {

/// The size limit of a text input other than a scenario CSV (which passes its own, from the
/// scenario-file cap and the machine's memory): 256 MiB, far above any case or spec (MATPOWER's
/// largest published case is ~20 MB).
inline constexpr std::size_t kMaxTextInputBytes = std::size_t{256} << 20;

/// Reads `in` (opened by the caller, who words its own "cannot read" message) to its end in
/// 1 MiB chunks. Throws InputError "PATH:LINE: byte N is a NUL (0x00): not a text file …" at the
/// first NUL byte (no text format nadir reads has one) and "PATH: more than M MiB …" beyond
/// max_bytes. `path` is the name the messages use.
std::string read_text_input(std::istream& in, std::string_view path, std::size_t max_bytes = kMaxTextInputBytes);

}  // namespace nadir::core
