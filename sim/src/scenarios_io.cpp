// Scenario files: `.npy` float64 (Q, N, m+n) and CSV `scenario,step,w_0,…` (docs/method.md §4).
// Both readers hold the whole set in memory and check every value once, so that fill() is a plain
// copy and a bad value is reported with its place before any simulation starts. A `.npy` file is
// memory-mapped and checked in place (a pipe is read into a buffer as its bytes arrive); a CSV
// file is parsed into a vector.
#include <algorithm>
#include <bit>
#include <cerrno>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <cstdio>
#include <limits>
#include <memory>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "value_scan.hpp"
#include "nadir/core/memory.hpp"
#include "nadir/core/text_input.hpp"
#include "nadir/sim/error.hpp"
#include "nadir/sim/output_file.hpp"
#include "nadir/sim/scenarios.hpp"
#include "nadir/core/error.hpp"
#include "nadir/core/format.hpp"

namespace nadir::sim {
namespace {

static_assert(std::endian::native == std::endian::little,
              "scenario .npy I/O assumes a little-endian host");

// Shortest text that reads back as v (0.0075, not 0.0074999999999999997).
std::string fmt(double v) { return core::shortest(v); }

// A whole scenario set in memory, laid out [scenario][step][channel]. The values live in `owner`:
// a vector (CSV), a read-only map of the .npy file, or a buffer read from a pipe.
class MemorySource final : public ScenarioSource {
 public:
  MemorySource(std::shared_ptr<const void> owner, const double* data, long q, long n, int c)
      : owner_(std::move(owner)), data_(data), q_(q), n_(n), c_(c) {}
  long count() const override { return q_; }
  int channels() const override { return c_; }
  long steps() const override { return n_; }
  void fill(long i, long k0, long len, std::span<double> out) const override {
    if (i < 0 || i >= q_ || k0 < 0 || len < 0 || k0 + len > n_ ||
        out.size() < static_cast<std::size_t>(len * c_))
      throw std::out_of_range("ScenarioSource::fill: scenario " + std::to_string(i) + ", steps [" +
                              std::to_string(k0) + ", " + std::to_string(k0 + len) +
                              ") or output size out of range");
    const double* src = data_ + (i * n_ + k0) * c_;
    std::copy(src, src + len * c_, out.data());
  }
  // Straight from the array (a mapped file) into the block's lane-major chunk: the caller's
  // per-lane copy before its transpose was ~7 % of a `.npy` run.
  bool fill_lanes(std::span<const long> scenarios, long k0, long len, double* out, long stride) const override {
    const long lanes = static_cast<long>(scenarios.size());
    if (k0 < 0 || len < 0 || k0 + len > n_ || stride < lanes)
      throw std::out_of_range("ScenarioSource::fill_lanes: steps [" + std::to_string(k0) + ", " +
                              std::to_string(k0 + len) + ") or stride out of range");
    for (long l = 0; l < lanes; ++l)
      if (scenarios[l] < 0 || scenarios[l] >= q_)
        throw std::out_of_range("ScenarioSource::fill_lanes: scenario " + std::to_string(scenarios[l]) +
                                " out of range");
    const long width = len * c_;
    for (long l0 = 0; l0 < lanes; l0 += kLaneGroup) {
      const long nl = std::min(kLaneGroup, lanes - l0);
      const double* src[kLaneGroup];
      for (long l = 0; l < nl; ++l) src[l] = data_ + (scenarios[l0 + l] * n_ + k0) * c_;
      for (long tc = 0; tc < width; ++tc) {
        double* dst = out + tc * stride + l0;
        for (long l = 0; l < nl; ++l) dst[l] = src[l][tc];
      }
    }
    return true;
  }

 private:
  static constexpr long kLaneGroup = 64;  // source rows read together (pointers on the stack)
  std::shared_ptr<const void> owner_;
  const double* data_;
  long q_, n_;
  int c_;
};

std::unique_ptr<ScenarioSource> vector_source(std::vector<double> data, long q, long n, int c) {
  auto owner = std::make_shared<std::vector<double>>(std::move(data));
  const double* p = owner->data();
  return std::make_unique<MemorySource>(std::move(owner), p, q, n, c);
}

// An open file descriptor, closed on destruction.
struct Fd {
  int fd = -1;
  explicit Fd(int f) : fd(f) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// A read-only (copy-on-write when `writable`) private map of a whole file, unmapped on destruction.
class FileMap {
 public:
  FileMap(int fd, std::size_t size, bool writable, const std::string& path) : size_(size) {
    const int prot = PROT_READ | (writable ? PROT_WRITE : 0);
    void* p = ::mmap(nullptr, size, prot, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p == MAP_FAILED)
      throw InputError("cannot map scenario file '" + path + "' into memory: " + std::strerror(errno));
    p_ = p;
  }
  FileMap(const FileMap&) = delete;
  FileMap& operator=(const FileMap&) = delete;
  ~FileMap() { ::munmap(p_, size_); }
  unsigned char* bytes() const { return static_cast<unsigned char*>(p_); }

 private:
  void* p_ = nullptr;
  std::size_t size_ = 0;
};

// Checks one value; `where` describes its place for the message.
inline void check_value(double v, bool allow_unbounded, const std::string& path,
                        const auto& where) {
  if (!std::isfinite(v))
    throw InputError(path + ": " + where() + ": value " + fmt(v) +
                     " is not a finite number (NaN and Inf are never accepted)");
  if (!allow_unbounded && std::fabs(v) > 1.0)
    throw InputError(path + ": " + where() + ": value " + fmt(v) +
                     " has |w| > 1 (disturbances are normalised to [-1, 1]; pass "
                     "--allow-unbounded to accept it)");
}

// ---------------------------------------------------------------------------------------------
// .npy (format description: numpy.lib.format, versions 1.0, 2.0 and 3.0)

// Value of `key` in the header dict as raw text: a parenthesised tuple, or up to ',' / '}'.
std::string npy_field(const std::string& header, const std::string& key, const std::string& path) {
  const std::size_t at = header.find("'" + key + "'");
  if (at == std::string::npos)
    throw InputError(path + ": .npy header has no '" + key + "' entry (header: " + header + ")");
  std::size_t p = header.find(':', at);
  if (p == std::string::npos) throw InputError(path + ": malformed .npy header: " + header);
  p = header.find_first_not_of(" \t", p + 1);
  if (p == std::string::npos) throw InputError(path + ": malformed .npy header: " + header);
  std::size_t e;
  if (header[p] == '(') {
    e = header.find(')', p);
    if (e == std::string::npos) throw InputError(path + ": malformed .npy header: " + header);
    ++e;
  } else {
    e = header.find_first_of(",}", p);
    if (e == std::string::npos) e = header.size();
  }
  std::string v = header.substr(p, e - p);
  while (!v.empty() && (v.back() == ' ' || v.back() == '\t')) v.pop_back();
  return v;
}

// Reads exactly n bytes (fewer only at the end of the file); returns the count read.
std::size_t read_fully(int fd, void* buf, std::size_t n, const std::string& path) {
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, static_cast<char*>(buf) + got, n - got);
    if (r == 0) break;
    if (r < 0) {
      if (errno == EINTR) continue;
      throw InputError("reading scenario file '" + path + "' failed: " + std::strerror(errno));
    }
    got += static_cast<std::size_t>(r);
  }
  return got;
}

void byte_swap(double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    v[i] = std::bit_cast<double>(__builtin_bswap64(std::bit_cast<std::uint64_t>(v[i])));
}

// A .npy file is memory-mapped (a regular file) or read without zero-filling (a pipe), and its
// values are checked in place: no second copy of the data is made. The shape is checked against
// the file's size before anything of that size is mapped or allocated. `fd` is just past the magic.
std::unique_ptr<ScenarioSource> read_npy(const std::string& path, int fd, int channels, long steps,
                                         bool allow_unbounded) {
  unsigned char pre[12];  // the caller has read the 6-byte magic: the fd is at the version
  if (read_fully(fd, pre + 6, 4, path) != 4) throw InputError(path + ": truncated .npy file (no header)");
  const int major = pre[6];
  std::uint32_t hlen = 0;
  std::size_t offset = 10;
  if (major == 1) {
    hlen = pre[8] | (pre[9] << 8);
  } else if (major == 2 || major == 3) {
    if (read_fully(fd, pre + 10, 2, path) != 2) throw InputError(path + ": truncated .npy header");
    hlen = pre[8] | (pre[9] << 8) | (pre[10] << 16) | (static_cast<std::uint32_t>(pre[11]) << 24);
    offset = 12;
  } else {
    throw InputError(path + ": unsupported .npy format version " + std::to_string(major) +
                     " (supported: 1, 2, 3)");
  }
  if (hlen > (1u << 24)) throw InputError(path + ": truncated or malformed .npy header");
  std::string header(hlen, '\0');
  if (read_fully(fd, header.data(), hlen, path) != hlen) throw InputError(path + ": truncated .npy header");
  offset += hlen;

  const std::string descr = npy_field(header, "descr", path);
  bool swap = false;
  if (descr == "'<f8'") {
    swap = false;
  } else if (descr == "'>f8'") {
    swap = true;
  } else {
    throw InputError(path + ": .npy dtype " + descr +
                     " is not supported; scenario files hold float64 ('<f8'); hint: save "
                     "np.asarray(w, dtype='<f8')");
  }
  const std::string fortran = npy_field(header, "fortran_order", path);
  if (fortran != "False")
    throw InputError(path + ": .npy array is in Fortran order; hint: save "
                     "np.ascontiguousarray(w)");
  const std::string shape_text = npy_field(header, "shape", path);
  std::vector<long> shape;
  {
    std::size_t p = shape_text.find('(');
    const std::size_t e = shape_text.find(')');
    if (p == std::string::npos || e == std::string::npos)
      throw InputError(path + ": malformed .npy shape " + shape_text);
    ++p;
    while (p < e) {
      while (p < e && (shape_text[p] == ' ' || shape_text[p] == ',')) ++p;
      if (p >= e) break;
      long v = 0;
      const auto r = std::from_chars(shape_text.data() + p, shape_text.data() + e, v);
      if (r.ec != std::errc() || v < 0)
        throw InputError(path + ": malformed .npy shape " + shape_text);
      shape.push_back(v);
      p = static_cast<std::size_t>(r.ptr - shape_text.data());
    }
  }
  const std::string expected = "(Q, " + std::to_string(steps) + ", " + std::to_string(channels) +
                               ") = (scenarios, steps N, channels m+n)";
  if (shape.size() != 3)
    throw InputError(path + ": .npy array has shape " + shape_text + " (" +
                     std::to_string(shape.size()) + " dimensions) but scenario files have shape " +
                     expected);
  if (shape[0] < 1)
    throw InputError(path + ": .npy array has shape " + shape_text + ": it holds no scenario");
  if (shape[1] != steps || shape[2] != channels)
    throw InputError(path + ": .npy array has shape " + shape_text + " but this run needs " +
                     expected + "; hint: the steps must match horizon/dt and the channels the "
                     "case's m + n buses");
  const long q = shape[0];
  // Bytes the shape claims, in 128 bits: a header may claim any shape.
  const unsigned __int128 need = static_cast<unsigned __int128>(q) * static_cast<unsigned long>(steps) *
                                 static_cast<unsigned long>(channels) * 8u;
  auto decimal = [](unsigned __int128 v) {
    std::string t;
    do {
      t.insert(t.begin(), static_cast<char>('0' + static_cast<int>(v % 10)));
      v /= 10;
    } while (v > 0);
    return t;
  };
  auto truncated = [&](const std::string& has) {
    return InputError(path + ": truncated .npy data: shape " + shape_text + " needs " +
                      decimal(need) + " bytes of data, the file has " + has);
  };
  if (need > (static_cast<unsigned __int128>(1) << 62))
    throw truncated("far fewer (no file holds that much)");
  const std::size_t total = static_cast<std::size_t>(q) * steps * channels;
  const double bound = allow_unbounded ? std::numeric_limits<double>::max() : 1.0;
  std::shared_ptr<const void> owner;
  double* values = nullptr;
  struct stat sb{};
  if (::fstat(fd, &sb) != 0)
    throw InputError("cannot stat scenario file '" + path + "': " + std::strerror(errno));
  if (S_ISREG(sb.st_mode)) {
    const std::size_t size = static_cast<std::size_t>(sb.st_size);
    const std::size_t have = size - offset;  // offset ≤ size: the header was read from the file
    if (need > have) throw truncated(std::to_string(have));
    if (need < have)
      throw InputError(path + ": .npy file has data beyond the " + shape_text +
                       " array; hint: re-save it with np.save");
    auto map = std::make_shared<FileMap>(fd, size, swap, path);
    unsigned char* base = map->bytes() + offset;
    if (reinterpret_cast<std::uintptr_t>(base) % alignof(double) == 0) {
      values = reinterpret_cast<double*>(base);
      owner = std::move(map);
    } else {  // a header whose length breaks the alignment np.save keeps: one aligned copy
      auto copy = std::shared_ptr<double[]>(std::make_unique_for_overwrite<double[]>(total));
      std::memcpy(copy.get(), base, total * 8);
      values = copy.get();
      owner = std::move(copy);
    }
  } else {
    // A pipe or a device: no size to check first, so the buffer grows with what arrives.
    std::vector<double> data;
    constexpr std::size_t kChunk = 1 << 17;  // values per read
    while (data.size() < total) {
      const std::size_t n = std::min(kChunk, total - data.size());
      const std::size_t old = data.size();
      data.resize(old + n);  // zero-fills at most one chunk beyond what has arrived
      const std::size_t got = read_fully(fd, data.data() + old, n * 8, path);
      if (got != n * 8) throw truncated(std::to_string(old * 8 + got));
    }
    char extra;
    if (read_fully(fd, &extra, 1, path) != 0)
      throw InputError(path + ": .npy file has data beyond the " + shape_text +
                       " array; hint: re-save it with np.save");
    auto vec = std::make_shared<std::vector<double>>(std::move(data));
    values = vec->data();
    owner = std::move(vec);
  }
  if (swap) byte_swap(values, total);
  const std::size_t a = detail::first_bad_value(values, total, bound);
  if (a < total) {
    check_value(values[a], allow_unbounded, path, [&] {
      const std::size_t c = a % channels, k = (a / channels) % steps, sc = a / channels / steps;
      return "scenario " + std::to_string(sc) + ", step " + std::to_string(k) + ", channel " +
             std::to_string(c);
    });
  }
  return std::make_unique<MemorySource>(std::move(owner), values, q, steps, channels);
}

// ---------------------------------------------------------------------------------------------
// CSV

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::unique_ptr<ScenarioSource> read_csv(const std::string& path, std::string text, int channels,
                                         long steps, bool allow_unbounded) {
  const long ncols = 2 + channels;
  const long newlines = std::count(text.begin(), text.end(), '\n') + 1;
  // Upper bound on the number of scenarios: every (scenario, step) needs its own row.
  const long max_q = newlines / steps;
  std::vector<double> data;
  std::vector<unsigned char> seen;  // (scenario, step) pairs already read
  std::vector<long> first_line;     // line of each scenario's first row, for messages
  long q = 0;
  long line_no = 0;
  // A UTF-8 byte-order mark (spreadsheets write one) is skipped, not read as part of a field.
  std::size_t pos = text.rfind("\xEF\xBB\xBF", 0) == 0 ? 3 : 0;
  bool header_done = false;
  std::string_view all(text);
  std::vector<std::string_view> f;
  f.reserve(ncols);
  while (pos < all.size()) {
    std::size_t e = all.find('\n', pos);
    if (e == std::string_view::npos) e = all.size();
    std::string_view line = trim(all.substr(pos, e - pos));
    pos = e + 1;
    ++line_no;
    if (line.empty()) continue;
    const auto at = [&] { return path + ":" + std::to_string(line_no) + ": "; };
    // Split into fields (the vector is reused: no allocation per row).
    f.clear();
    std::size_t p = 0;
    while (true) {
      const std::size_t c = line.find(',', p);
      f.push_back(trim(line.substr(p, c == std::string_view::npos ? line.npos : c - p)));
      if (c == std::string_view::npos) break;
      p = c + 1;
    }
    if (!header_done) {
      header_done = true;
      const char ch = f[0].empty() ? ' ' : f[0][0];
      if (!(std::isdigit(static_cast<unsigned char>(ch)) || ch == '-' || ch == '+')) {
        if (f[0] != "scenario" || f.size() < 2 || f[1] != "step")
          throw InputError(at() + "header must start with 'scenario,step' (got '" +
                           std::string(line.substr(0, 40)) + "')");
        if (static_cast<long>(f.size()) != ncols)
          throw InputError(at() + "header has " + std::to_string(f.size()) +
                           " columns but this run needs 2 + channels = " + std::to_string(ncols) +
                           " (scenario,step,w_0,…,w_" + std::to_string(channels - 1) +
                           "); hint: one column per bus of the case, in [G; L] order");
        continue;
      }
    }
    if (static_cast<long>(f.size()) != ncols)
      throw InputError(at() + "row has " + std::to_string(f.size()) + " fields but this run needs "
                       "2 + channels = " + std::to_string(ncols) + " (scenario,step,w_0,…,w_" +
                       std::to_string(channels - 1) + ")");
    long s = 0, k = 0;
    {
      auto r = std::from_chars(f[0].data(), f[0].data() + f[0].size(), s);
      if (r.ec != std::errc() || r.ptr != f[0].data() + f[0].size() || s < 0)
        throw InputError(at() + "scenario index '" + std::string(f[0]) +
                         "' is not an integer ≥ 0");
      r = std::from_chars(f[1].data(), f[1].data() + f[1].size(), k);
      if (r.ec != std::errc() || r.ptr != f[1].data() + f[1].size() || k < 0)
        throw InputError(at() + "step index '" + std::string(f[1]) + "' is not an integer ≥ 0");
    }
    if (k >= steps)
      throw InputError(at() + "step " + std::to_string(k) + " is outside 0…" +
                       std::to_string(steps - 1) + " (this run has N = " + std::to_string(steps) +
                       " steps); hint: the steps must match horizon/dt");
    if (s >= max_q)
      throw InputError(at() + "scenario " + std::to_string(s) + " cannot be complete: the file has " +
                       "only " + std::to_string(newlines) + " lines and every scenario needs N = " +
                       std::to_string(steps) + " rows");
    if (s >= q) {
      q = s + 1;
      data.resize(static_cast<std::size_t>(q) * steps * channels, 0.0);
      seen.resize(static_cast<std::size_t>(q) * steps, 0);
      first_line.resize(q, 0);
    }
    if (!first_line[s]) first_line[s] = line_no;
    const std::size_t row = static_cast<std::size_t>(s) * steps + k;
    if (seen[row])
      throw InputError(at() + "scenario " + std::to_string(s) + ", step " + std::to_string(k) +
                       " appears a second time; hint: each (scenario, step) pair once");
    seen[row] = 1;
    for (int c = 0; c < channels; ++c) {
      std::string_view t = f[2 + c];
      if (!t.empty() && t.front() == '+') t.remove_prefix(1);  // from_chars rejects a '+' sign
      double v = 0.0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
      if (r.ec == std::errc::result_out_of_range && r.ptr == t.data() + t.size()) {
        // Overflow (never accepted) or underflow to a subnormal/zero (accepted as strtod reads it).
        v = std::strtod(std::string(t).c_str(), nullptr);
        if (!std::isfinite(v))
          throw InputError(at() + "column w_" + std::to_string(c) + ": value '" + std::string(t) +
                           "' is out of the range of a double (not a finite number)");
      } else if (r.ec != std::errc() || r.ptr != t.data() + t.size())
        throw InputError(at() + "column w_" + std::to_string(c) + ": '" + std::string(f[2 + c]) +
                         "' is not a number");
      check_value(v, allow_unbounded, path, [&] {
        return "line " + std::to_string(line_no) + ", column w_" + std::to_string(c);
      });
      data[row * channels + c] = v;
    }
  }
  if (q == 0) throw InputError(path + ": no scenario rows (expected scenario,step,w_0,… rows)");
  for (long s = 0; s < q; ++s)
    for (long k = 0; k < steps; ++k)
      if (!seen[static_cast<std::size_t>(s) * steps + k]) {
        if (!first_line[s])
          throw InputError(path + ": scenario " + std::to_string(s) + " is missing (the file has "
                           "scenarios up to " + std::to_string(q - 1) + ")");
        throw InputError(path + ": scenario " + std::to_string(s) + " has no row for step " +
                         std::to_string(k) + " (every scenario needs steps 0…" +
                         std::to_string(steps - 1) + ", N = horizon/dt)");
      }
  return vector_source(std::move(data), q, steps, channels);
}

void check_write_range(const ScenarioSource& source, long first, long count) {
  if (first < 0 || count < 1 || first > source.count() - count)
    throw InputError("cannot write scenarios " + std::to_string(first) + " … " +
                     std::to_string(first + count - 1) + ": the source has scenarios 0 … " +
                     std::to_string(source.count() - 1));
}

std::string npy_header(long count, long n, int c) {
  std::string header = "{'descr': '<f8', 'fortran_order': False, 'shape': (" +
                       std::to_string(count) + ", " + std::to_string(n) + ", " +
                       std::to_string(c) + "), }";
  // Magic (6) + version (2) + length (2) + header + '\n' padded to a multiple of 64 bytes.
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  return header;
}

long digits(long v) {
  long d = 1;
  while (v >= 10) {
    v /= 10;
    ++d;
  }
  return d;
}

std::string gib(long long bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g GiB", static_cast<double>(bytes) / static_cast<double>(1LL << 30));
  return buf;
}

// Opens the output and refuses, before writing a byte, a file larger than the cap or than the
// free space of its file system (a device or pipe has no such limit).
void check_scenario_file(const std::string& path, long long bytes, bool estimate) {
  const OutputTarget target = resolve_output(path, "scenario file");
  const std::string size = (estimate ? "up to " : "") + std::to_string(bytes) + " bytes (" + gib(bytes) + ")";
  if (target.kind != OutputKind::kAtomic) return;
  if (bytes > kMaxScenarioFileBytes)
    throw InputError("cannot write scenario file '" + path + "': it would hold " + size +
                     ", above the limit of " + gib(kMaxScenarioFileBytes) +
                     "; write fewer scenarios (--scenarios) or a shorter horizon");
  const long long free = free_bytes_for(target);
  if (free >= 0 && bytes > free)
    throw InputError("cannot write scenario file '" + path + "': it would hold " + size +
                     " but its file system has " + std::to_string(free) + " bytes free");
}

}  // namespace

std::unique_ptr<ScenarioSource> read_scenarios_file(const std::string& path, int channels,
                                                    long steps, bool allow_unbounded) {
  if (channels < 1 || steps < 1)
    throw InputError("reading '" + path + "': channels = " + std::to_string(channels) +
                     " and steps = " + std::to_string(steps) + " must both be ≥ 1");
  const bool npy_name =
      path.size() >= 4 && (path.compare(path.size() - 4, 4, ".npy") == 0 ||
                           path.compare(path.size() - 4, 4, ".NPY") == 0);
  {
    Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
    if (fd.fd < 0) throw InputError("cannot open scenario file '" + path + "': " + std::strerror(errno));
    struct stat sb{};
    const bool regular = ::fstat(fd.fd, &sb) == 0 && S_ISREG(sb.st_mode);
    char magic[6] = {};
    // A regular file is sniffed with pread (the reader starts again at 0); a stream is .npy by
    // name only (its first bytes cannot be read twice).
    const bool is_npy = regular ? ::pread(fd.fd, magic, 6, 0) == 6 && std::memcmp(magic, "\x93NUMPY", 6) == 0
                                : npy_name;
    if (is_npy) {
      if (!regular && (read_fully(fd.fd, magic, 6, path) != 6 || std::memcmp(magic, "\x93NUMPY", 6) != 0))
        throw InputError(path + ": named .npy but does not start with the .npy magic '\\x93NUMPY'");
      if (regular) ::lseek(fd.fd, 6, SEEK_SET);
      return read_npy(path, fd.fd, channels, steps, allow_unbounded);
    }
    if (npy_name)
      throw InputError(path + ": named .npy but does not start with the .npy magic '\\x93NUMPY'");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open scenario file '" + path + "': " + std::strerror(errno));
  // The text and its values are both held: at most half the machine's memory, and the scenario
  // file cap (an endless /dev/urandom or pipe is refused there, a binary at its first NUL byte).
  std::size_t limit = static_cast<std::size_t>(kMaxScenarioFileBytes);
  if (const std::size_t memory = core::physical_memory_bytes(); memory > 0) limit = std::min(limit, memory / 2);
  std::string text = core::read_text_input(in, path, limit);
  return read_csv(path, std::move(text), channels, steps, allow_unbounded);
}

void write_scenarios_npy(const std::string& path, const ScenarioSource& source, long first,
                         long count, const std::atomic<bool>* stop) {
  check_write_range(source, first, count);
  const long n = source.steps();
  const int c = source.channels();
  const std::string header = npy_header(count, n, c);
  check_scenario_file(path, scenario_file_bytes(path, source, first, count), false);
  OutputFile out(path, "scenario file");
  out.write(std::string_view("\x93NUMPY\x01\x00", 8));
  const char len[2] = {static_cast<char>(header.size() & 0xFF), static_cast<char>(header.size() >> 8)};
  out.write(std::string_view(len, 2));
  out.write(header);
  const long chunk = std::max(1L, (1L << 17) / c);
  std::vector<double> buf(static_cast<std::size_t>(chunk) * c);
  for (long s = first; s < first + count; ++s)
    for (long k0 = 0; k0 < n; k0 += chunk) {
      core::throw_if_stopped(stop);  // `out` then removes its temporary file
      const long len_k = std::min(chunk, n - k0);
      source.fill(s, k0, len_k, buf);
      out.write(std::string_view(reinterpret_cast<const char*>(buf.data()),
                                 static_cast<std::size_t>(len_k) * c * sizeof(double)));
    }
  out.commit();
}

void write_scenarios_csv(const std::string& path, const ScenarioSource& source, long first,
                         long count, const std::atomic<bool>* stop) {
  check_write_range(source, first, count);
  const long n = source.steps();
  const int c = source.channels();
  check_scenario_file(path, scenario_file_bytes(path, source, first, count), true);
  OutputFile out(path, "scenario file");
  std::string line = "scenario,step";
  for (int ch = 0; ch < c; ++ch) line += ",w_" + std::to_string(ch);
  line += '\n';
  out.write(line);
  const long chunk = std::max(1L, (1L << 14) / c);
  std::vector<double> buf(static_cast<std::size_t>(chunk) * c);
  std::string text;
  char num[64];
  for (long s = first; s < first + count; ++s)
    for (long k0 = 0; k0 < n; k0 += chunk) {
      core::throw_if_stopped(stop);  // `out` then removes its temporary file
      const long len_k = std::min(chunk, n - k0);
      source.fill(s, k0, len_k, buf);
      text.clear();
      for (long k = 0; k < len_k; ++k) {
        auto r = std::to_chars(num, num + sizeof num, s - first);
        text.append(num, r.ptr);
        text.push_back(',');
        r = std::to_chars(num, num + sizeof num, k0 + k);
        text.append(num, r.ptr);
        for (int ch = 0; ch < c; ++ch) {
          text.push_back(',');
          // 17 significant digits always round-trip a double exactly.
          r = std::to_chars(num, num + sizeof num, buf[k * c + ch], std::chars_format::general, 17);
          text.append(num, r.ptr);
        }
        text.push_back('\n');
      }
      out.write(text);
    }
  out.commit();
}

long long scenario_file_bytes(const std::string& path, const ScenarioSource& source, long first,
                              long count) {
  const long long n = source.steps(), c = source.channels();
  const bool npy = path.size() >= 4 && path.compare(path.size() - 4, 4, ".npy") == 0;
  // Saturates instead of overflowing: anything near the limit is refused anyway.
  const long long cap = std::numeric_limits<long long>::max() / 4;
  auto mul = [&](long long a, long long b) { return a != 0 && b > cap / a ? cap : a * b; };
  if (npy) {
    const long long header = 10 + static_cast<long long>(npy_header(count, n, static_cast<int>(c)).size());
    return std::min(cap, header + mul(mul(count, n), c * 8));
  }
  // CSV, an upper bound: every value takes at most 24 characters with its comma
  // ("-1.2345678901234567e-308,"), the indices their digits.
  const long long row = digits(first + count) + 1 + digits(n) + c * 25 + 1;
  return std::min(cap, 14 + 5 * c + mul(mul(count, n), row));
}

void write_scenarios(const std::string& path, const ScenarioSource& source, long first, long count,
                     const std::atomic<bool>* stop) {
  const bool npy = path.size() >= 4 && path.compare(path.size() - 4, 4, ".npy") == 0;
  if (npy) write_scenarios_npy(path, source, first, count, stop);
  else write_scenarios_csv(path, source, first, count, stop);
}

}  // namespace nadir::sim
