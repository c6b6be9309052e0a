// Writing output files without damage (output_file.hpp).
#include "nadir/sim/output_file.hpp"

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "nadir/sim/error.hpp"

namespace nadir::sim {

namespace {

namespace fs = std::filesystem;

std::string quote(const std::string& path, const std::string& what) {
  return "'" + path + "'" + (what.empty() ? "" : " (" + what + ")");
}

[[noreturn]] void refuse(const std::string& path, const std::string& what, const std::string& why) {
  throw OutputPathError("cannot write " + quote(path, what) + ": " + why);
}

bool starts_with(const std::string& s, std::string_view prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// The descriptor a /dev/stdout-like path stands for, or −1.
int descriptor_of(const std::string& path) {
  if (path == "/dev/stdout") return 1;
  if (path == "/dev/stderr") return 2;
  for (std::string_view prefix : {"/dev/fd/", "/proc/self/fd/"}) {
    if (!starts_with(path, prefix)) continue;
    int fd = -1;
    const char* b = path.data() + prefix.size();
    const char* e = path.data() + path.size();
    const auto [p, ec] = std::from_chars(b, e, fd);
    if (ec == std::errc() && p == e && fd >= 0) return fd;
  }
  return -1;
}

std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

OutputTarget in_place(const std::string& given, const std::string& path, const std::string& what) {
  OutputTarget t;
  t.path = given;
  t.target = path;
  t.kind = OutputKind::kInPlace;
  t.fd = descriptor_of(path);
  if (t.fd >= 0) {
    if (::fcntl(t.fd, F_GETFD) < 0) refuse(given, what, "descriptor " + std::to_string(t.fd) + " is not open");
    return t;
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) refuse(given, what, std::strerror(errno));
  if (S_ISDIR(st.st_mode)) refuse(given, what, "it is a directory");
  if (::access(path.c_str(), W_OK) != 0) refuse(given, what, std::strerror(errno));
  return t;
}

}  // namespace

OutputTarget resolve_output(const std::string& path, const std::string& what) {
  if (path.empty()) refuse(path, what, "the path is empty");
  if (path == "-") return OutputTarget{path, path, OutputKind::kStdout, 1};
  // /dev and /proc hold devices and views of descriptors: never replace anything there.
  if (starts_with(path, "/dev/") || starts_with(path, "/proc/")) return in_place(path, path, what);
  std::string p = path;
  for (int links = 0;; ++links) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0) {
      if (errno != ENOENT) refuse(path, what, std::strerror(errno));
      break;  // does not exist (yet): created at commit
    }
    if (!S_ISLNK(st.st_mode)) {
      if (S_ISDIR(st.st_mode)) refuse(path, what, "it is a directory");
      if (!S_ISREG(st.st_mode)) return in_place(path, p, what);  // device, FIFO, socket
      if (::access(p.c_str(), W_OK) != 0)
        refuse(path, what, "the file exists and is not writable (" + std::string(std::strerror(errno)) + ")");
      break;
    }
    if (links >= 40) refuse(path, what, "more than 40 symbolic links");
    // Follow the link: the file it names is the output (the link itself stays).
    std::string buf(4096, '\0');
    const ssize_t n = ::readlink(p.c_str(), buf.data(), buf.size());
    if (n < 0) refuse(path, what, std::strerror(errno));
    buf.resize(static_cast<std::size_t>(n));
    p = buf.front() == '/' ? buf : (fs::path(folder_of(p)) / buf).string();
    if (starts_with(p, "/dev/") || starts_with(p, "/proc/")) return in_place(path, p, what);
  }
  const std::string folder = folder_of(p);
  struct stat dir {};
  if (::stat(folder.c_str(), &dir) != 0 || !S_ISDIR(dir.st_mode))
    refuse(path, what, "the folder '" + folder + "' does not exist");
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    refuse(path, what, "the folder '" + folder + "' is not writable");
  return OutputTarget{path, p, OutputKind::kAtomic, -1};
}

void check_outputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                   const std::vector<std::pair<std::string, std::string>>& inputs) {
  struct Id {
    dev_t dev;
    ino_t ino;
    bool operator==(const Id&) const = default;
  };
  auto id_of = [](const std::string& p, Id& id) {
    struct stat st {};
    if (::stat(p.c_str(), &st) != 0) return false;
    id = {st.st_dev, st.st_ino};
    return true;
  };
  std::vector<std::pair<Id, const std::pair<std::string, std::string>*>> in_ids;
  for (const auto& in : inputs) {
    Id id{};
    if (!in.second.empty() && id_of(in.second, id)) in_ids.emplace_back(id, &in);
  }
  struct Seen {
    std::string flag, path, normal;
    bool has_id;
    Id id;
  };
  std::vector<Seen> seen;
  for (const auto& [flag, path] : outputs) {
    if (path.empty()) continue;
    const OutputTarget t = resolve_output(path, flag);
    if (t.kind == OutputKind::kStdout) continue;
    Id id{};
    const bool has_id = id_of(t.target, id);
    if (has_id)
      for (const auto& [iid, in] : in_ids)
        if (iid == id)
          refuse(path, flag, "it is the input " + in->first + " '" + in->second +
                                 "'; an output never overwrites an input: choose another path");
    if (t.kind != OutputKind::kAtomic) continue;  // devices and pipes may take several outputs
    const std::string normal = fs::absolute(fs::path(t.target)).lexically_normal().string();
    for (const Seen& s : seen)
      if (s.normal == normal || (has_id && s.has_id && s.id == id))
        refuse(path, flag, "it is also the output of " + s.flag + " '" + s.path +
                               "'; give each output its own path");
    seen.push_back({flag, path, normal, has_id, id});
  }
}

OutputFile::OutputFile(const std::string& path, const std::string& what)
    : target_(resolve_output(path, what)), what_(what) {
  if (target_.fd >= 0) {
    // Text already printed through the C++ streams goes out first, in order.
    std::cout.flush();
    std::cerr.flush();
    fd_ = target_.fd;
    return;
  }
  if (target_.kind == OutputKind::kInPlace) {
    fd_ = ::open(target_.target.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY);
    if (fd_ < 0) fail("opening it", errno);
    own_fd_ = true;
    return;
  }
  static std::atomic<unsigned> counter{0};
  tmp_ = target_.target + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    tmp_.clear();
    fail("creating a temporary file next to it", errno);
  }
  own_fd_ = true;
  struct stat st {};
  if (::stat(target_.target.c_str(), &st) == 0 && S_ISREG(st.st_mode))
    if (::fchmod(fd_, st.st_mode & 07777) != 0) fail("keeping the permissions of the file it replaces", errno);
}

OutputFile::~OutputFile() {
  if (own_fd_ && fd_ >= 0) ::close(fd_);
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

void OutputFile::fail(const std::string& doing, int err) {
  if (own_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  tmp_.clear();
  std::string why = std::strerror(err);
  if (err == ENOSPC) why += " (the disk or device is full)";
  throw InputError("cannot write " + quote(target_.path, what_) + ": " + doing + " failed: " + why);
}

void OutputFile::write(std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("writing", errno);
    }
    bytes.remove_prefix(static_cast<std::size_t>(n));
  }
}

void OutputFile::commit() {
  if (committed_) return;
  if (target_.kind == OutputKind::kAtomic) {
    if (::fsync(fd_) != 0) fail("flushing to disk", errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("closing", errno);
    if (::rename(tmp_.c_str(), target_.target.c_str()) != 0) fail("renaming the temporary file", errno);
    tmp_.clear();
  } else if (own_fd_) {
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("closing", errno);
  }
  committed_ = true;
}

void write_output(const std::string& path, std::string_view text, const std::string& what) {
  OutputFile out(path, what);
  out.write(text);
  out.commit();
}

long long free_bytes_for(const OutputTarget& target) {
  struct statvfs v {};
  if (::statvfs(folder_of(target.target).c_str(), &v) != 0) return -1;
  return static_cast<long long>(v.f_bavail) * static_cast<long long>(v.f_frsize);
}

}  // namespace nadir::sim
