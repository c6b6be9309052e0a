// Outputs unchanged ("golden" test). Runs every example of tests/golden/examples.tsv (the README's
// examples, at short horizons or small Q where the README's own would take more than a few
// seconds) and every entry of the bad-input catalogue (tests/bad_inputs/manifest.tsv) through the
// built `nadir`, and compares the exit code, standard output, standard error and every file the
// command wrote with tests/golden/examples/<name>.txt and tests/golden/bad_inputs/<name>.txt.
//
// Regenerate after an intended change of an output, then read the diff and say in the commit
// message what changed and why:
//
//   NADIR_UPDATE_GOLDEN=1 ctest --test-dir build -R GoldenOutputs
//
// Masked, because they legitimately vary between runs or builds (tests/golden/README.md): the
// version and git commit, temporary and source paths, wall times and rates, the thread count the
// machine offers, and the screen's configuration hash (it covers the build). Everything else
// (every message, warnings included) is compared byte for byte, except that numbers are compared
// as numbers to a tolerance that only rounding can explain (numbers_agree below): another CPU, or
// another vectorisation of the same build, may change the last bit of a result.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using nadir::testing::slurp;

fs::path source_dir() {
  const char* src = std::getenv("NADIR_SOURCE_DIR");
  return fs::path(src ? src : ".");
}
fs::path golden_dir() { return source_dir() / "tests" / "golden"; }
fs::path bad_files_dir() { return source_dir() / "tests" / "bad_inputs" / "files"; }
bool updating() {
  const char* u = std::getenv("NADIR_UPDATE_GOLDEN");
  return u && std::string(u) == "1";
}

struct Example {
  std::string name, args;
  int line = 0;
};

// Reads a tab-separated manifest: `name<TAB>args` (examples.tsv) or the bad-input catalogue's
// `name<TAB>code<TAB>fragment<TAB>args`; '#' lines and blank lines skipped.
std::vector<Example> read_manifest(const fs::path& path, std::size_t columns) {
  std::ifstream in(path);
  EXPECT_TRUE(in) << "cannot read " << path;
  std::vector<Example> out;
  std::string line;
  for (int no = 1; std::getline(in, line); ++no) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cols;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cols.push_back(c);
    if (cols.size() != columns) {
      ADD_FAILURE() << path << ":" << no << ": expected " << columns << " tab-separated columns";
      continue;
    }
    out.push_back({cols.front(), cols.back(), no});
  }
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// ---- Masks ------------------------------------------------------------------------------------

// The version and commit of the binary under test, from `nadir --version` ("nadir V (git C)"):
// the binary's own, even when this test program was compiled at another commit.
struct Build {
  std::string version, commit;
};
const Build& build() {
  static const Build b = [] {
    const auto r = nadir::testing::run_nadir("--version");
    static const std::regex re(R"re(^nadir (\S+) \(git ([^)]+)\))re");
    std::smatch m;
    Build out;
    if (std::regex_search(r.out, m, re)) out = {m[1].str(), m[2].str()};
    EXPECT_FALSE(out.commit.empty()) << "cannot read the version from `nadir --version`: " << r.out;
    return out;
  }();
  return b;
}

struct Masks {
  std::string tmp;                   // the run's working folder, shown as {tmp}
  std::set<std::string> hashes;      // screen configuration hashes seen in this run's outputs
};

// Config hashes (16 hex digits, they cover the nadir build) are collected from every output of a
// run first, then replaced wherever they appear (text, JSON, the CSV table's config column).
void collect_hashes(const std::string& text, Masks& m) {
  static const std::regex re(R"re((?:config_hash": "|config |this run )([0-9a-f]{16})\b)re");
  for (std::sregex_iterator it(text.begin(), text.end(), re), end; it != end; ++it)
    m.hashes.insert((*it)[1].str());
}

// Line rules: what varies from run to run inside a line (wall times, rates, thread counts).
std::string mask_line(std::string line) {
  static const std::vector<std::pair<std::regex, std::string>> rules = {
      {std::regex(R"re("(wall_seconds|points_per_second)": [-+0-9.eE]+)re"), R"("$1": "<wall>")"},
      {std::regex(R"re(\bwall [-+0-9.eE]+ s\b)re"), "wall <t> s"},
      {std::regex(R"re(computed in [-+0-9.eE]+ s \([-+0-9.eE]+ points/s\))re"), "computed in <t> s (<rate> points/s)"},
      {std::regex(R"re(simulations, [-+0-9.eE]+ s\])re"), "simulations, <t> s]"},
      {std::regex(R"re(\b[0-9]+ thread\(s\) available(, using [0-9]+)?)re"), "<n> thread(s) available$1"},
      // The memory checks name the machine's physical memory, which another machine has not.
      {std::regex(R"re(this machine's [-+0-9.eE]+ GB of memory)re"), "this machine's <mem> GB of memory"},
      // The free-space checks name the free bytes of the test's file system.
      {std::regex(R"re(file system has [0-9]+ bytes free)re"), "file system has <free> bytes free"},
  };
  for (const auto& [re, to] : rules) line = std::regex_replace(line, re, to);
  return line;
}

// Splits a CSV line at the commas outside double quotes, keeping each field's text as written.
std::vector<std::string> split_csv_keep_quotes(const std::string& line) {
  std::vector<std::string> f(1);
  bool quoted_field = false;
  for (char c : line) {
    if (c == '"') quoted_field = !quoted_field;
    if (c == ',' && !quoted_field) f.emplace_back();
    else f.back() += c;
  }
  return f;
}

// Tables whose last column is a wall time: the text tables of `nadir compare` (header ends in
// "wall s") and CSV files with a wall_seconds column.
std::string mask_text(const std::string& text, const Masks& m) {
  std::string s = text;
  const Build& b = build();
  s = replace_all(s, b.version + " (git " + b.commit + ")", "<version>");
  s = replace_all(s, b.version + " " + b.commit, "<version>");
  s = replace_all(s, b.commit, "<commit>");
  if (!m.tmp.empty()) s = replace_all(s, m.tmp, "{tmp}");
  if (source_dir().is_absolute()) {
    s = replace_all(s, bad_files_dir().string(), "{dir}");
    s = replace_all(s, source_dir().string(), "{src}");
  }
  for (const auto& h : m.hashes) s = replace_all(s, h, "<config-hash>");

  std::ostringstream out;
  std::istringstream in(s);
  bool wall_table = false;        // inside a text table whose last column is "wall s"
  long csv_wall = -1;             // column index of wall_seconds in a CSV file
  static const std::regex last_token(R"re(\s+\S+$)re");
  for (std::string line; std::getline(in, line);) {
    if (csv_wall >= 0 && !line.empty()) {
      std::vector<std::string> f = split_csv_keep_quotes(line);
      if (csv_wall < static_cast<long>(f.size()) && !f[csv_wall].empty()) {
        f[csv_wall] = "<wall>";
        line.clear();
        for (std::size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
      }
    } else if (wall_table) {
      if (line.empty() || line[0] == '(') wall_table = false;
      else line = std::regex_replace(line, last_token, "  <t>");
    }
    if (line.size() >= 6 && line.compare(line.size() - 6, 6, "wall s") == 0) wall_table = true;
    if (csv_wall < 0 && line.find(",wall_seconds") != std::string::npos &&
        line.find(' ') == std::string::npos) {
      std::stringstream ls(line);
      long k = 0;
      for (std::string c; std::getline(ls, c, ','); ++k)
        if (c == "wall_seconds") csv_wall = k;
    }
    out << mask_line(line) << "\n";
  }
  std::string r = out.str();
  if (!s.empty() && s.back() != '\n') r.pop_back();
  return r;
}

// ---- Running one example ------------------------------------------------------------------------

// FNV-1a 64-bit, to name the content of a file too large to store.
std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

bool is_text(const std::string& s) { return s.find('\0') == std::string::npos; }

// The text with every number rounded to 9 significant digits, for the digest of a large file: a
// change in the last bit of a number (another CPU, see numbers_agree) must not change the digest.
// (A number within 1e-16 of a rounding boundary of 9 digits could still flip it: about one in
// 10^7 numbers.)
std::string rounded(const std::string& text) {
  static const std::regex number(R"re([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)re");
  std::string out;
  std::size_t at = 0;
  for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it) {
    out.append(text, at, static_cast<std::size_t>(it->position()) - at);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", std::strtod(it->str().c_str(), nullptr));
    out += buf;
    at = static_cast<std::size_t>(it->position() + it->length());
  }
  out.append(text, at, std::string::npos);
  return out;
}

// A written file: whole when small (JSON always), else its size, digest, head and tail, so that
// a regeneration diff stays readable (a large CSV or SVG changes in its digest line).
std::string file_section(const std::string& name, const std::string& raw, const Masks& m) {
  std::ostringstream s;
  if (!is_text(raw)) {
    s << "== file " << name << " (binary, " << raw.size() << " bytes, fnv1a64 " << fnv1a64(raw) << ")\n";
    return s.str();
  }
  const std::string text = mask_text(raw, m);
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  const bool json = name.size() > 5 && name.compare(name.size() - 5, 5, ".json") == 0;
  const std::size_t kHead = 30, kTail = 5;
  if (json || lines.size() <= kHead + kTail + 20) {
    s << "== file " << name << "\n" << text;
    if (!text.empty() && text.back() != '\n') s << "\n== (no newline at end of file)\n";
    return s.str();
  }
  s << "== file " << name << " (" << lines.size() << " lines, fnv1a64 " << fnv1a64(rounded(text))
    << " of the masked text, numbers to 9 digits; the first " << kHead << " and the last " << kTail << " lines)\n";
  for (std::size_t i = 0; i < kHead; ++i) s << lines[i] << "\n";
  s << "...\n";
  for (std::size_t i = lines.size() - kTail; i < lines.size(); ++i) s << lines[i] << "\n";
  return s.str();
}

// Runs `nadir ARGS` (through /bin/sh) in a fresh working folder holding a copy of
// tests/golden/files/; {tmp} is that folder, {dir} the bad-input files, {nadir} the binary (for
// examples that chain commands with &&). Returns the golden text of the run.
std::string run_example(const std::string& args_template, const fs::path& work) {
  const char* bin_env = std::getenv("NADIR_BIN");
  const std::string bin = bin_env ? bin_env : "nadir";
  fs::remove_all(work);
  fs::create_directories(work / "run");
  const fs::path run = work / "run";
  std::set<std::string> inputs;
  if (fs::exists(golden_dir() / "files"))
    for (const auto& f : fs::directory_iterator(golden_dir() / "files")) {
      fs::copy_file(f.path(), run / f.path().filename());
      inputs.insert(f.path().filename().string());
    }
  std::string args = replace_all(args_template, "{dir}", quoted(bad_files_dir()));
  args = replace_all(args, "{tmp}", quoted(run));
  args = replace_all(args, "{nadir}", bin);
  const fs::path out = work / "stdout", err = work / "stderr";
  // A subshell, so that the redirections cover every command of a chain.
  const std::string cmd = "cd " + quoted(run) + " && ( " + bin + " " + args + " ) > " + quoted(out) + " 2> " +
                          quoted(err) + " < /dev/null";
  const int status = std::system(cmd.c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;

  std::map<std::string, std::string> files;  // every file the command wrote, by relative path
  for (const auto& f : fs::recursive_directory_iterator(run)) {
    if (!f.is_regular_file()) continue;
    const std::string rel = fs::relative(f.path(), run).string();
    if (inputs.count(rel)) continue;
    files[rel] = slurp(f.path());
  }
  Masks m;
  m.tmp = run.string();
  const std::string sout = slurp(out), serr = slurp(err);
  collect_hashes(sout, m);
  collect_hashes(serr, m);
  for (const auto& [name, text] : files) collect_hashes(text, m);

  std::ostringstream g;
  g << "# golden output of tests/apps/test_golden.cpp; regenerate: NADIR_UPDATE_GOLDEN=1 ctest "
       "--test-dir build -R GoldenOutputs\n";
  g << "$ nadir " << args_template << "\n";
  g << "== exit " << code << "\n";
  auto section = [&](const char* title, const std::string& text) {
    g << "== " << title << "\n" << mask_text(text, m);
    if (!text.empty() && text.back() != '\n') g << "\n== (no newline at end of " << title << ")\n";
  };
  section("stdout", sout);
  section("stderr", serr);
  for (const auto& [name, text] : files) g << file_section(name, text, m);
  fs::remove_all(work);
  return g.str();
}

// ---- Comparing ------------------------------------------------------------------------------

// Two numbers agree when they differ by what rounding can explain. A result printed to 17
// significant digits (round trip) may change in its last bit on another CPU (a fused multiply-add,
// another summation order of a vectorised reduction, another vector width: AVX2 against AVX-512): a
// relative change of ~1e-16 per operation, amplified by the conditioning of the computation. 1e-9
// relative leaves seven orders of magnitude for that and still catches every change of a decision
// (another grid point of the bisection is at least tol/μ_max ≈ 1e-4 relative away, another
// scenario or bus changes the text). A number that is a difference of much larger ones has only an
// absolute accuracy: the robustness ρ at a threshold (≈ 5e-8 Hz, from frequencies of ~50 Hz) moved
// by 1.4e-14 between an AVX2 and an AVX-512 host, and a power-flow mismatch of 2e-14 p.u. is
// rounding noise with no stable digit. Outputs are in units where magnitudes stay below ~1e4 (MW,
// Hz, rad, p.u., s), whose rounding is below 1e4 · 2.2e-16 ≈ 2e-12 per operation on the operands:
// numbers within 1e-12 of each other agree.
bool numbers_agree(double a, double b, double rel = 1e-9) {
  if (a == b) return true;
  if (std::fabs(a - b) <= 1e-12) return true;
  return std::fabs(a - b) <= rel * std::max(std::fabs(a), std::fabs(b));
}

// The relative tolerance of a number measured against CVODE's adaptive reference: the step
// advice's probe errors of `nadir case` (JSON keys error, error_half, order, accurate_dt,
// needed_dt; sim/src/step_advice.cpp). The reference (rtol 1e-10) carries a global error of ~1e-7
// of the frequency deviation, and a last-bit change in the right-hand side changes CVODE's step
// sequence and so that error's realisation: on MATPOWER case39 the probe error 6.2e-5 moved by
// 6.2e-8 (1e-3 relative, the same shift in error and error_half: the reference's) and the fitted
// order p = log2(error/error_half) by 1.5e-3 between an AVX2 and an AVX-512 host. A step derived
// as probe_dt·(target/error)^(1/p) then moves by |Δ ln error|/p + ln(target/error)·|Δp|/p² ≈
// 1e-3 + 5.1·1.5e-3 ≈ 0.9 %; 2 % is twice that. Every other number: 1e-9 (numbers_agree).
double tolerance_after(const std::string& text_before) {
  for (const char* key : {"\"error\": ", "\"error_half\": ", "\"order\": ", "\"accurate_dt\": ", "\"needed_dt\": "}) {
    const std::size_t n = std::char_traits<char>::length(key);
    if (text_before.size() >= n && text_before.compare(text_before.size() - n, n, key) == 0) return 2e-2;
  }
  return 1e-9;
}

// The texts equal when every number is replaced by a placeholder, and the numbers agree pairwise.
bool texts_agree(const std::string& want, const std::string& got) {
  if (want == got) return true;
  static const std::regex number(R"re([-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?)re");
  auto split = [](const std::string& s, std::string& text, std::vector<double>& nums, std::vector<double>& tols) {
    std::size_t at = 0;
    for (std::sregex_iterator it(s.begin(), s.end(), number), end; it != end; ++it) {
      text.append(s, at, static_cast<std::size_t>(it->position()) - at);
      tols.push_back(tolerance_after(text));
      text += '#';
      nums.push_back(std::strtod(it->str().c_str(), nullptr));
      at = static_cast<std::size_t>(it->position() + it->length());
    }
    text.append(s, at, std::string::npos);
  };
  std::string tw, tg;
  std::vector<double> nw, ng, rw, rg;
  split(want, tw, nw, rw);
  split(got, tg, ng, rg);
  if (tw != tg || nw.size() != ng.size()) return false;
  for (std::size_t i = 0; i < nw.size(); ++i)
    if (!numbers_agree(nw[i], ng[i], rw[i])) return false;
  return true;
}

// The first line where two texts differ, with two lines of context, for the failure message.
std::string first_difference(const std::string& want, const std::string& got) {
  std::vector<std::string> a, b;
  std::istringstream ia(want), ib(got);
  for (std::string l; std::getline(ia, l);) a.push_back(l);
  for (std::string l; std::getline(ib, l);) b.push_back(l);
  std::size_t i = 0;
  while (i < a.size() && i < b.size() && texts_agree(a[i], b[i])) ++i;
  std::ostringstream s;
  s << "first difference at line " << i + 1 << ":\n";
  for (std::size_t k = i >= 2 ? i - 2 : 0; k < i; ++k) s << "   " << a[k] << "\n";
  s << " - " << (i < a.size() ? a[i] : "<end of golden file>") << "\n";
  s << " + " << (i < b.size() ? b[i] : "<end of output>") << "\n";
  return s.str();
}

// Runs every example of a manifest and compares with (or, when updating, writes) its golden file;
// golden files that no example names any more fail (or, when updating, are removed).
void check_all(const std::vector<Example>& examples, const std::string& folder) {
  const fs::path dir = golden_dir() / folder;
  const bool update = updating();
  if (update) fs::create_directories(dir);
  const fs::path work = nadir::testing::temp_path("golden_" + folder);
  const fs::path actual_dir = nadir::testing::temp_path("golden_actual_" + folder);
  std::set<std::string> names;
  for (const Example& e : examples) {
    EXPECT_TRUE(names.insert(e.name).second) << "duplicate example name " << e.name;
    const std::string got = run_example(e.args, work);
    const fs::path golden = dir / (e.name + ".txt");
    if (update) {
      // Rewritten only when it does not agree, so that regenerating on another CPU leaves the
      // files whose only change is rounding alone.
      if (!fs::exists(golden) || !texts_agree(slurp(golden), got)) {
        std::ofstream(golden, std::ios::binary) << got;
        std::cout << "[golden] wrote " << golden << "\n";
      }
      continue;
    }
    if (!fs::exists(golden)) {
      ADD_FAILURE() << folder << "/" << e.name << ".txt: no golden file for line " << e.line
                    << " (a new entry: regenerate with NADIR_UPDATE_GOLDEN=1 ctest --test-dir build -R GoldenOutputs)";
      continue;
    }
    const std::string want = slurp(golden);
    if (!texts_agree(want, got)) {
      fs::create_directories(actual_dir);
      const fs::path actual = actual_dir / (e.name + ".txt");
      std::ofstream(actual, std::ios::binary) << got;
      ADD_FAILURE() << "output of `nadir " << e.args << "` changed (" << folder << "/" << e.name
                    << ".txt)\n" << first_difference(want, got) << "whole diff: diff -u " << golden
                    << " " << actual << "\nif the change is intended: NADIR_UPDATE_GOLDEN=1 ctest --test-dir build -R GoldenOutputs";
    }
  }
  if (!fs::exists(dir)) return;
  for (const auto& f : fs::directory_iterator(dir)) {
    const std::string stem = f.path().stem().string();
    if (f.path().extension() != ".txt" || names.count(stem)) continue;
    if (update) {
      fs::remove(f.path());
      std::cout << "[golden] removed " << f.path() << " (no example of that name)\n";
    } else {
      ADD_FAILURE() << f.path() << " belongs to no example any more: regenerate with NADIR_UPDATE_GOLDEN=1";
    }
  }
}

TEST(GoldenOutputs, NumbersAgreeToRoundingAndNothingElse) {
  // The last-bit changes another CPU produced (CI, 2026-12-17) agree ...
  EXPECT_TRUE(texts_agree("\"euler_spectral_radius\": 0.9935092132235275,",
                          "\"euler_spectral_radius\": 0.9935092132235274,"));
  EXPECT_TRUE(texts_agree("--mu 0.13298211040403768", "--mu 0.13298211040403773"));
  EXPECT_TRUE(texts_agree("mismatch 2.02e-14 pu", "mismatch 1.75e-14 pu"));
  // An AVX2 against an AVX-512 host (2026-12-18): ρ at a threshold, a difference of frequencies,
  // keeps an absolute accuracy only; the step advice's errors follow CVODE's step sequence.
  EXPECT_TRUE(texts_agree("\"binding_rho\": 5.338378628039209e-08,", "\"binding_rho\": 5.33838004912468e-08,"));
  EXPECT_TRUE(texts_agree("\"error\": 6.200648552674953e-05,\n\"error_half\": 3.050970068218683e-05,\n"
                          "\"order\": 1.0231510947983264,",
                          "\"error\": 6.206878174753115e-05,\n\"error_half\": 3.0571995650741984e-05,\n"
                          "\"order\": 1.0216570995344294,"));
  // ... every change a reader could see does not.
  EXPECT_FALSE(texts_agree("μ* = 0.1329821 p.u.", "μ* = 0.1329822 p.u."));
  EXPECT_FALSE(texts_agree("at generator bus 2", "at generator bus 1"));
  EXPECT_FALSE(texts_agree("mismatch 2.02e-14 pu", "mismatch 2.02e-10 pu"));
  EXPECT_FALSE(texts_agree("ρ = 1", "ρ = -1"));
  EXPECT_FALSE(texts_agree("1 2", "1 2 3"));
  EXPECT_FALSE(texts_agree("status ok", "status bad"));
  // The absolute allowance is for rounding, not for small values that changed ...
  EXPECT_FALSE(texts_agree("\"binding_rho\": 5.3e-08,", "\"binding_rho\": 5.4e-08,"));
  // ... and the step advice's 2 % only for its own keys: a 5 % change of its error is seen, and
  // so is 0.2 % of any other number.
  EXPECT_FALSE(texts_agree("\"error\": 6.2e-05,", "\"error\": 6.51e-05,"));
  EXPECT_FALSE(texts_agree("\"max_error\": 6.2e-05,", "\"max_error\": 6.21e-05,"));
  EXPECT_FALSE(texts_agree("\"rho\": 6.2e-05,", "\"rho\": 6.21e-05,"));
  EXPECT_EQ(rounded("x 0.99350921322352751 y 3"), rounded("x 0.99350921322352742 y 3"));
}

TEST(GoldenOutputs, ReadmeExamplesAreUnchanged) {
  const auto examples = read_manifest(golden_dir() / "examples.tsv", 2);
  ASSERT_GE(examples.size(), 10u);
  check_all(examples, "examples");
}

TEST(GoldenOutputs, BadInputCatalogueIsUnchanged) {
  const auto entries = read_manifest(source_dir() / "tests" / "bad_inputs" / "manifest.tsv", 4);
  ASSERT_GE(entries.size(), 40u);
  check_all(entries, "bad_inputs");
}

}  // namespace
