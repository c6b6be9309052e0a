#pragma once
// Writing output files without damage (docs/reliability.md, "Outputs").
//
// What a path names decides how it is written:
//  - "-": standard output, written in place;
//  - a path under /dev/ or /proc/, or a character device, FIFO or socket (/dev/null, /dev/full,
//    /dev/stdout, the /dev/fd/N of a shell's `>(…)`, a named pipe): written in place, never
//    replaced; /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N write to the process's
//    descriptor itself. Every write and the close are checked, so /dev/full is an error;
//  - anything else (a regular file, a path that does not exist yet, a symlink to either, which is
//    followed to its target): written to a temporary file next to the target and renamed over
//    it, so that a failed write never leaves a half file in place of a good one and never
//    replaces anything but the target. A replaced file keeps its permissions.
// check_outputs() runs before any work: a mistyped output path must not cost a 30 s run, and an
// output that names one of the inputs (or another output) is refused.
#include <atomic>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "nadir/sim/error.hpp"

namespace nadir::sim {

/// An output path that is refused (unwritable, a directory, an input, another output). Nothing
/// may then be written to it, not even an error report.
class OutputPathError : public InputError {
 public:
  explicit OutputPathError(const std::string& what) : InputError(what, Kind::kOutputPath) {}
};

enum class OutputKind {
  kStdout,   ///< "-"
  kInPlace,  ///< a device, FIFO, socket or a /dev/ or /proc/ path: opened and written as it is
  kAtomic    ///< a regular file (existing or not): temporary file + rename
};

struct OutputTarget {
  std::string path;    ///< as given
  std::string target;  ///< kAtomic: the file that is replaced (symlinks followed); else = path
  OutputKind kind = OutputKind::kAtomic;
  int fd = -1;         ///< kStdout / a /dev/fd-like path: the descriptor written to (else −1)
};

/// Resolves `path` and checks that it can be written: not empty, not a directory, its folder
/// exists and is writable, a symlink chain ends (40 links at most). `what` names the flag in
/// messages (e.g. "--json"). Throws InputError.
OutputTarget resolve_output(const std::string& path, const std::string& what);

/// resolve_output() for every (flag, path) of `outputs` with a non-empty path, and refuses an
/// output that is the same file as one of the (flag, path) `inputs` (compared by device and inode,
/// so symlinks and hard links are seen through; inputs that name no file, such as a built-in case,
/// are skipped) or as another output. Outputs written in place (devices, pipes, "-") are exempt
/// from the comparison between outputs. Call it before the work starts.
void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::pair<std::string, std::string>>& inputs);

/// One output being written. Throws InputError (with the system's reason) when the file cannot be
/// opened, a write fails or the close fails. Until commit() the target is untouched; a file that
/// is destroyed without commit() removes its temporary file.
class OutputFile {
 public:
  explicit OutputFile(const std::string& path, const std::string& what = "output");
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  const OutputTarget& target() const { return target_; }
  void write(std::string_view bytes);
  /// Closes (checked); kAtomic: flushes to disk and renames over the target.
  void commit();

 private:
  [[noreturn]] void fail(const std::string& doing, int err);
  OutputTarget target_;
  std::string what_;
  std::string tmp_;  // kAtomic: the temporary file
  int fd_ = -1;
  bool own_fd_ = false;
  bool committed_ = false;
};

/// Writes `text` to `path` as described above ("-" = standard output).
void write_output(const std::string& path, std::string_view text, const std::string& what = "output");

/// Bytes available to an unprivileged writer on the file system that holds `target`'s folder
/// (statvfs f_bavail × f_frsize); −1 when unknown.
long long free_bytes_for(const OutputTarget& target);

}  // namespace nadir::sim
