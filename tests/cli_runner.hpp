#pragma once
// Runs the built `nadir` executable ($NADIR_BIN, set by CTest) for end-to-end tests: exit code,
// standard output and standard error kept apart, standard input closed.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace nadir::testing {

struct CliRun {
  int code = -1;
  std::string out, err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A unique path in the temporary folder for this process.
inline std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("nadir_cli_" + std::to_string(::getpid()) + "_" + name);
}

inline CliRun run_nadir(const std::string& args) {
  const char* bin = std::getenv("NADIR_BIN");
  const auto out = temp_path("stdout"), err = temp_path("stderr");
  const std::string cmd = std::string(bin ? bin : "nadir") + " " + args + " > " + out.string() +
                          " 2> " + err.string() + " < /dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace nadir::testing
