// Interruption: SIGINT/SIGTERM during `nadir bisect`, `compare` and `screen` stops the
// workers, writes the JSON with status "interrupted" and what is known so far, exits with 130
// (README, "Exit codes"), and leaves no half-written output: every output file is either absent,
// the previous good file, or a complete new one, and no temporary file is left behind.
//
// The signal is sent only once the command's handler is installed (the SigCgt mask of
// /proc/PID/status has the signal's bit: before that the default action would kill the process)
// and, for screen, once the first row of the table is on disk, so the run is mid-way for sure.
// The runs are long enough (Q = 10^6, ieee9) that they cannot finish before the signal arrives.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli_runner.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;
using nadir::testing::slurp;
using Clock = std::chrono::steady_clock;

/// A `nadir` child process with stdout/stderr in files of `dir`.
struct Child {
  pid_t pid = -1;
  fs::path out, err;
};

Child spawn_nadir(const std::vector<std::string>& args, const fs::path& dir) {
  const char* bin = std::getenv("NADIR_BIN");
  std::vector<std::string> argv_s{bin ? bin : "nadir"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  Child c;
  c.out = dir / "stdout";
  c.err = dir / "stderr";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int rc = posix_spawn(&c.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  EXPECT_EQ(rc, 0) << "cannot start " << argv[0];
  return c;
}

/// True once the process catches `sig` (its handler is installed). False if it exited first.
bool wait_for_handler(pid_t pid, int sig, double timeout_s) {
  const auto t0 = Clock::now();
  while (std::chrono::duration<double>(Clock::now() - t0).count() < timeout_s) {
    std::ifstream st("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    bool alive = false;
    while (std::getline(st, line)) {
      if (line.rfind("State:", 0) == 0) alive = line.find('Z') == std::string::npos;
      if (line.rfind("SigCgt:", 0) == 0) {
        const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
        if (alive && (mask >> (sig - 1) & 1ULL)) return true;
      }
    }
    if (!alive) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

/// Exit code (or −signal) of the child, waiting at most timeout_s; kills it after that.
int wait_exit(pid_t pid, double timeout_s) {
  const auto t0 = Clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout_s) {
      ::kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      ADD_FAILURE() << "the process did not stop within " << timeout_s << " s of the signal";
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = nadir::testing::temp_path(name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// No temporary file of write_text_atomic ("PATH.tmp.PID") is left in dir.
void expect_no_temporaries(const fs::path& dir) {
  for (const auto& f : fs::directory_iterator(dir))
    EXPECT_EQ(f.path().filename().string().find(".tmp."), std::string::npos) << "left behind: " << f.path();
}

/// Waits for the handler, sends sig, and returns the exit code; the stderr text is in err.
int interrupt(const Child& c, int sig, std::string& err, double settle_s = 0.3) {
  if (!wait_for_handler(c.pid, sig, 120.0)) {
    err = slurp(c.err);
    const int code = wait_exit(c.pid, 10.0);
    ADD_FAILURE() << "the command never installed its signal handler (exit " << code << ")\n" << err;
    return code;
  }
  // A little more time so that workers are inside a round of simulations, not before the first.
  std::this_thread::sleep_for(std::chrono::duration<double>(settle_s));
  ::kill(c.pid, sig);
  const int code = wait_exit(c.pid, 300.0);  // the rounds in flight finish first (slow under ASan)
  err = slurp(c.err);
  return code;
}

const std::vector<std::string> kLongBisect = {"bisect", "--case", "ieee9", "--horizon", "60",
                                              "--scenarios", "1000000", "--validate", "1000"};

TEST(Interrupt, SigintDuringBisectWritesInterruptedJsonWithAnUpperBoundAndExits130) {
  const fs::path dir = fresh_dir("int_bisect");
  const fs::path json = dir / "result.json", plot = dir / "figure.svg";
  std::vector<std::string> args = kLongBisect;
  for (const char* a : {"--json", json.c_str(), "--plot", plot.c_str()}) args.push_back(a);
  const Child c = spawn_nadir(args, dir);
  std::string err;
  const int code = interrupt(c, SIGINT, err);
  EXPECT_EQ(code, 130) << err;
  ASSERT_TRUE(fs::exists(json)) << err;
  const auto j = nlohmann::json::parse(slurp(json));  // a whole JSON document: parse() throws on a cut one
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["Q"], 1000000);
  // μ̂ over the scenarios checked so far: a grid point in (0, μ_max], an upper bound on μ*_Q.
  EXPECT_GT(j["mu_star"].get<double>(), 0.0);
  EXPECT_LE(j["mu_star"].get<double>(), 100.0);
  EXPECT_FALSE(j["mu_star_is_lower_bound"].get<bool>());
  EXPECT_LT(j["simulations"].get<long>(), 1000000) << "the run went on to the end instead of stopping";
  // Nothing is certified after an interruption: no audit, no convex bound, no validation.
  EXPECT_FALSE(j["audit"]["ran"].get<bool>());
  EXPECT_TRUE(j["risk"]["eps_convex"].is_null());
  EXPECT_FALSE(j["validation"]["ran"].get<bool>());
  EXPECT_FALSE(fs::exists(plot)) << "no figure of an unfinished run";
  const std::string out = slurp(c.out);
  EXPECT_NE(out.find("INTERRUPTED"), std::string::npos) << out;
  EXPECT_NE(out.find("upper bound on μ*_Q"), std::string::npos) << out;
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, SigtermDuringBisectReplacesThePreviousJsonWithACompleteOne) {
  const fs::path dir = fresh_dir("int_bisect_term");
  const fs::path json = dir / "result.json";
  { std::ofstream(json) << "{\"status\": \"previous\"}\n"; }
  std::vector<std::string> args = kLongBisect;
  args.insert(args.end(), {"--quiet", "--json", json.string()});
  const Child c = spawn_nadir(args, dir);
  std::string err;
  EXPECT_EQ(interrupt(c, SIGTERM, err), 130) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["command"], "bisect");
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, KilledBisectLeavesThePreviousJsonUntouched) {
  // SIGKILL cannot be caught: the run dies mid-way, and the good file from before must survive
  // whole (results are written to PATH.tmp.PID and renamed only when complete).
  const fs::path dir = fresh_dir("int_bisect_kill");
  const fs::path json = dir / "result.json";
  const std::string previous = "{\"status\": \"previous\"}\n";
  { std::ofstream(json) << previous; }
  std::vector<std::string> args = kLongBisect;
  args.insert(args.end(), {"--quiet", "--json", json.string()});
  const Child c = spawn_nadir(args, dir);
  ASSERT_TRUE(wait_for_handler(c.pid, SIGINT, 120.0)) << slurp(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(c.pid, SIGKILL);
  EXPECT_EQ(wait_exit(c.pid, 60.0), -SIGKILL);
  EXPECT_EQ(slurp(json), previous);
  fs::remove_all(dir);
}

TEST(Interrupt, SigintDuringCompareWritesInterruptedJsonAndCsvAndExits130) {
  const fs::path dir = fresh_dir("int_compare");
  const fs::path json = dir / "study.json", csv = dir / "study.csv";
  const Child c = spawn_nadir({"compare", "--case", "ieee9", "--horizon", "60", "--scenarios", "50",
                               "--quiet", "--json", json.string(), "--csv", csv.string()},
                              dir);
  std::string err;
  EXPECT_EQ(interrupt(c, SIGINT, err), 130) << err;
  ASSERT_TRUE(fs::exists(json)) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["command"], "compare");
  // The CSV is whole: a header and rows of the same number of fields.
  std::ifstream in(csv);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header)) << "empty CSV";
  const auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  while (std::getline(in, line)) EXPECT_EQ(fields(line), fields(header)) << line;
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, SigtermDuringScreenKeepsWholeRowsAndResumeFinishesTheTable) {
  const fs::path dir = fresh_dir("int_screen");
  const fs::path table = dir / "table.csv", json = dir / "screen.json";
  const std::vector<std::string> base = {"screen", "--case", "ieee9", "--horizon", "20", "--scenarios", "500",
                                         "--vary", "load_scale=0.8:1.2:15", "--quiet", "--out", table.string()};
  std::vector<std::string> args = base;
  args.insert(args.end(), {"--json", json.string()});
  const Child c = spawn_nadir(args, dir);
  // Wait for the first data row: the run is then certainly between points, mid-way.
  const auto t0 = Clock::now();
  auto rows_in = [&] {
    std::ifstream in(table);
    long n = 0;
    for (std::string l; std::getline(in, l);) n += !l.empty() && l[0] != '#';
    return n;
  };
  while (rows_in() < 2 && std::chrono::duration<double>(Clock::now() - t0).count() < 300) {
    int st = 0;
    if (waitpid(c.pid, &st, WNOHANG) == c.pid) FAIL() << "screen ended before the signal\n" << slurp(c.err);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::string err;
  EXPECT_EQ(interrupt(c, SIGTERM, err, 0.0), 130) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  const long computed = j["computed"].get<long>(), left = j["left"].get<long>();
  EXPECT_GT(left, 0) << "the screen finished before the signal: make it longer";
  EXPECT_EQ(computed + left, 15);
  expect_no_temporaries(dir);
  // --resume keeps the rows already there and computes only the rest.
  std::vector<std::string> again = base;
  again.insert(again.end(), {"--resume", "--json", json.string()});
  std::string cmd;
  for (const auto& a : again) cmd += "'" + a + "' ";
  const auto r = nadir::testing::run_nadir(cmd);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j2 = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j2["status"], "ok");
  EXPECT_EQ(j2["resumed"].get<long>(), computed);
  EXPECT_EQ(j2["computed"].get<long>(), left);
  EXPECT_EQ(j2["rows"].size(), 15u);
  fs::remove_all(dir);
}

// The stop flag is polled inside every simulation, so a signal during a long
// validation or during a round of CVODE refinements ends the run within seconds, not at the end
// of the round (minutes before). The bounds below are generous for a shared or sanitized build.
int interrupt_soon(const Child& c, int sig, double settle_s, double within_s, std::string& err) {
  if (!wait_for_handler(c.pid, sig, 120.0)) {
    err = slurp(c.err);
    ADD_FAILURE() << "the command never installed its signal handler\n" << err;
    return wait_exit(c.pid, 10.0);
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(settle_s));
  ::kill(c.pid, sig);
  const int code = wait_exit(c.pid, within_s);
  err = slurp(c.err);
  return code;
}

TEST(Interrupt, SigtermDuringALongValidationStopsWithinSeconds) {
  const fs::path dir = fresh_dir("int_validate");
  const fs::path json = dir / "result.json";
  // 10 scenarios are bisected at once; then 10^8 validation simulations would take hours.
  const Child c = spawn_nadir({"bisect", "--case", "smib", "--scenarios", "10", "--validate", "100000000",
                               "--json", json.string()},
                              dir);
  std::string err;
  EXPECT_EQ(interrupt_soon(c, SIGTERM, 3.0, 30.0, err), 130) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_TRUE(j["validation"]["interrupted"].get<bool>());
  EXPECT_LT(j["validation"]["scenarios"].get<long>(), 100000000);
  EXPECT_EQ(j["checked"], 10) << "the search itself completed";
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, SigintDuringCvodeRefinementsStopsWithinSeconds) {
  const fs::path dir = fresh_dir("int_cvode");
  const fs::path json = dir / "result.json";
  const Child c = spawn_nadir({"bisect", "--case", "ieee9", "--integrator", "cvode", "--horizon", "60",
                               "--scenarios", "1000", "--json", json.string()},
                              dir);
  std::string err;
  EXPECT_EQ(interrupt_soon(c, SIGINT, 2.0, 60.0, err), 130) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_LT(j["checked"].get<long>(), 1000);
  EXPECT_EQ(j["risk"]["Q"], j["checked"]) << "the bound is for the scenarios checked only";
  fs::remove_all(dir);
}

// Every long loop of every command polls the flag, not only the bisection's simulations: the
// worst-case pipeline (certificates, falsifier), `bisect --with-worst` after its bisection, and
// the scenario file --write-scenarios writes before the search. Before, `worst` had no handler
// at all, `--with-worst` ran after the handler was removed (the signal killed the process), and
// the scenario file was written before the handler was installed.
TEST(Interrupt, SigintDuringWorstWritesInterruptedJsonAndExits130) {
  const fs::path dir = fresh_dir("int_worst");
  const fs::path json = dir / "worst.json", html = dir / "worst.html";
  // ieee9 over 60 s: the certificates and the falsifier take about 20 s on an idle machine.
  const Child c = spawn_nadir({"worst", "--case", "ieee9", "--json", json.string(), "--report", html.string()}, dir);
  std::string err;
  EXPECT_EQ(interrupt_soon(c, SIGINT, 1.0, 30.0, err), 130) << err;
  ASSERT_TRUE(fs::exists(json)) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "interrupted");
  EXPECT_EQ(j["worst"]["status"], "interrupted");
  EXPECT_FALSE(j["worst"].contains("mu_cert_lure")) << "no bound from an unfinished pipeline";
  EXPECT_FALSE(fs::exists(html)) << "no report of an unfinished run";
  EXPECT_NE(slurp(c.out).find("interrupted"), std::string::npos) << slurp(c.out);
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, SigtermDuringBisectWithWorstStopsTheWorstCaseAndExits130) {
  const fs::path dir = fresh_dir("int_with_worst");
  const fs::path json = dir / "result.json";
  // One scenario without audit is bisected in seconds; the worst case after it (1800 s horizon)
  // takes ~20 s. The signal goes 0.5 s after the debug line that says the worst case starts.
  const Child c = spawn_nadir({"bisect", "--case", "ieee9", "--scenarios", "1", "--audit-points", "0",
                               "--with-worst", "--log-level", "debug", "--json", json.string()},
                              dir);
  const auto t0 = Clock::now();
  while (slurp(c.err).find("the worst case runs now") == std::string::npos &&
         std::chrono::duration<double>(Clock::now() - t0).count() < 120.0)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::string err;
  EXPECT_EQ(interrupt_soon(c, SIGTERM, 0.5, 30.0, err), 130) << err;
  ASSERT_TRUE(fs::exists(json)) << err;
  const auto j = nlohmann::json::parse(slurp(json));
  EXPECT_EQ(j["status"], "ok") << "the bisection itself completed";
  EXPECT_EQ(j["worst"]["status"], "interrupted");
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

TEST(Interrupt, SigintWhileWritingScenariosLeavesNoFileAndExits130) {
  const fs::path dir = fresh_dir("int_write_scenarios");
  const fs::path npy = dir / "scenarios.npy";
  // 20 000 scenarios × 1000 steps × 12 channels: a 1.9 GB file, seconds of writing.
  const Child c = spawn_nadir({"bisect", "--case", "ieee9", "--horizon", "5", "--scenarios", "20000",
                               "--write-scenarios", npy.string()},
                              dir);
  std::string err;
  EXPECT_EQ(interrupt_soon(c, SIGINT, 0.5, 30.0, err), 130) << err;
  EXPECT_FALSE(fs::exists(npy)) << "a partial scenario file at the final path";
  expect_no_temporaries(dir);
  fs::remove_all(dir);
}

}  // namespace
