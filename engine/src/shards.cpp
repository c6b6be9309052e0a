// Shards of a screen: I/N and its points (p mod N = I), which shard this run is (--shard I/N or a
// Slurm job array) and the file it writes.
#include <cstdlib>
#include <filesystem>

#include "nadir/engine/error.hpp"
#include "nadir/engine/screen.hpp"
#include "screen_text.hpp"

namespace nadir::engine {

void Shard::validate() const {
  require(count >= 1, "shard count N", std::to_string(count), "must be at least 1", "--shard I/N, 0 ≤ I < N");
  if (index < 0 || index >= count)
    throw InputError("shard index I = " + std::to_string(index) + " is out of range for N = " +
                     std::to_string(count) + ": I must be in 0 … " + std::to_string(count - 1) +
                     " (0-based, e.g. --shard 0/" + std::to_string(count) + ")");
}

Shard parse_shard(std::string_view text) {
  const std::string t(text);
  const auto slash = t.find('/');
  if (slash == std::string::npos)
    throw InputError("--shard '" + t + "': expected I/N with 0 ≤ I < N, e.g. --shard 0/3");
  const auto i = detail::parse_long(t.substr(0, slash)), n = detail::parse_long(t.substr(slash + 1));
  if (!i || !n) throw InputError("--shard '" + t + "': I and N must be whole numbers, e.g. --shard 0/3");
  Shard s{*i, *n};
  s.validate();
  return s;
}

std::vector<long> shard_points(long total, const Shard& shard) {
  shard.validate();
  std::vector<long> out;
  for (long p = shard.index; p < total; p += shard.count) out.push_back(p);
  return out;
}

SlurmArray SlurmArray::from_environment() {
  auto get = [](const char* name) {
    const char* v = std::getenv(name);
    return std::string(v ? v : "");
  };
  return {get("SLURM_ARRAY_TASK_ID"), get("SLURM_ARRAY_TASK_COUNT"), get("SLURM_ARRAY_TASK_MIN")};
}

ShardChoice resolve_shard(std::string_view flag, const SlurmArray& slurm) {
  ShardChoice c;
  if (!flag.empty()) {
    c.origin = "--shard " + std::string(flag);
    c.shard = parse_shard(flag);
    return c;
  }
  if (slurm.task_id.empty()) return c;
  if (slurm.task_count.empty())
    throw InputError("SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not: give --shard I/N");
  auto number = [](const char* name, const std::string& text) {
    char* end = nullptr;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (!end || *end != '\0') throw InputError(std::string(name) + " = '" + text + "' is not a whole number");
    return v;
  };
  const bool has_min = !slurm.task_min.empty();
  const long i = number("SLURM_ARRAY_TASK_ID", slurm.task_id) -
                 (has_min ? number("SLURM_ARRAY_TASK_MIN", slurm.task_min) : 0);
  c.shard = Shard{i, number("SLURM_ARRAY_TASK_COUNT", slurm.task_count)};
  c.origin = "SLURM_ARRAY_TASK_ID=" + slurm.task_id + (has_min ? " − SLURM_ARRAY_TASK_MIN=" + slurm.task_min : "") +
             ", SLURM_ARRAY_TASK_COUNT=" + slurm.task_count + " (use a contiguous --array such as 0-99)";
  try {
    c.shard.validate();
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " from " + c.origin);
  }
  return c;
}

std::string shard_path(const std::string& path, const Shard& s) {
  if (path.empty() || path == "-" || s.count == 1) return path;
  const auto brace = path.find("{shard}");
  if (brace != std::string::npos) return path.substr(0, brace) + std::to_string(s.index) + path.substr(brace + 7);
  const std::filesystem::path p(path);
  const std::string tag = ".shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count);
  return (p.parent_path() / (p.stem().string() + tag + p.extension().string())).string();
}

}  // namespace nadir::engine
