// Shard files of a sharded bisection (see bisect_shard.hpp).
#include "nadir/report/bisect_shard.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nadir/core/text_input.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/sim/json_text.hpp"
#include "nadir/core/format.hpp"

namespace nadir::report {

using engine::InputError;

std::string bisect_config_hash(const engine::ProblemOptions& problem, const engine::BisectOptions& options,
                               const std::string& build) {
  const std::string text = "kind=" + std::string(kBisectShardKind) + "\n" +
                           engine::config_text(problem, engine::PointSet{}, options, build);
  return core::hex16(engine::fnv1a64(text));
}

Json bisect_shard_json(const BisectShardFile& f) {
  const engine::BisectShardResult& r = f.result;
  Json j;
  j["kind"] = kBisectShardKind;
  j["format"] = 1;
  j["version"] = f.version;
  j["config_hash"] = f.config_hash;
  j["command"] = f.command;
  j["cwd"] = f.cwd;
  j["shard"] = {{"index", r.shard.index}, {"count", r.shard.count}};
  j["Q"] = r.Q;
  j["checked"] = r.checked;
  j["mu_max"] = r.mu_max;
  j["grid_step"] = r.grid_step;
  j["keep"] = r.keep;
  j["status"] = engine::to_string(r.status);
  Json smallest = Json::array();
  for (const auto& [t, i] : r.smallest) smallest.push_back({{"scenario", i}, {"threshold", t}});
  j["smallest"] = smallest;
  Json breaks = Json::array();
  for (const engine::RefinementBreak& b : r.breaks)
    breaks.push_back({{"scenario", b.scenario}, {"infeasible_mu", b.infeasible_mu}, {"feasible_mu", b.feasible_mu}});
  j["breaks"] = breaks;
  j["refinements"] = r.refinements;
  j["refinement_levels"] = r.refinement_levels;
  j["shared_bound_rounds"] = r.shared_bound_rounds;
  j["simulations"] = r.simulations;
  j["scenario_steps"] = r.scenario_steps;
  j["diverged"] = r.diverged;
  j["solver_failures"] = r.solver_failures;
  j["wall_seconds"] = r.wall_seconds;
  return j;
}

namespace {

Json parse_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read bisect shard '" + path + "'");
  const std::string text = core::read_text_input(in, path);
  // The checked parser: a key given twice is an error naming key, path and line (nlohmann alone
  // would keep the last value), as for every other file nadir reads.
  return sim::parse_checked_json(text, "bisect shard '" + path + "'");
}

// The field `key` of object `j`, of the type T. InputError naming the file (`what`: "bisect
// shard 'PATH'") and the field.
template <class T>
T field_of(const Json& j, const char* key, const std::string& what) {
  if (!j.is_object() || !j.contains(key)) throw InputError(what + ": missing field \"" + key + "\"");
  try {
    return j.at(key).get<T>();
  } catch (const nlohmann::json::exception&) {
    throw InputError(what + ": field \"" + key + "\" has the wrong type");
  }
}

template <class T>
T field(const Json& j, const char* key, const std::string& path) {
  return field_of<T>(j, key, "bisect shard '" + path + "'");
}

engine::BisectStatus status_from(const std::string& s, const std::string& path) {
  for (auto st : {engine::BisectStatus::kOk, engine::BisectStatus::kNotBinding,
                  engine::BisectStatus::kInfeasibleAtZero, engine::BisectStatus::kInterrupted})
    if (s == engine::to_string(st)) return st;
  throw InputError("bisect shard '" + path + "': unknown status '" + s + "'");
}

}  // namespace

BisectShardFile read_bisect_shard(const std::string& path) {
  const Json j = parse_file(path);
  if (!j.is_object() || !j.contains("kind") || j["kind"] != kBisectShardKind)
    throw InputError("'" + path + "' is not a bisect shard (no \"kind\": \"" + kBisectShardKind +
                     "\"); write shards with nadir bisect --shard I/N --json FILE");
  if (field<int>(j, "format", path) != 1)
    throw InputError("bisect shard '" + path + "': format " + std::to_string(field<int>(j, "format", path)) +
                     " is not known to this nadir (1)");
  BisectShardFile f;
  f.version = field<std::string>(j, "version", path);
  f.config_hash = field<std::string>(j, "config_hash", path);
  f.command = field<std::vector<std::string>>(j, "command", path);
  f.cwd = field<std::string>(j, "cwd", path);
  engine::BisectShardResult& r = f.result;
  const Json shard = field<Json>(j, "shard", path);
  r.shard.index = field<long>(shard, "index", path);
  r.shard.count = field<long>(shard, "count", path);
  r.Q = field<long>(j, "Q", path);
  r.checked = field<long>(j, "checked", path);
  r.mu_max = field<double>(j, "mu_max", path);
  r.grid_step = field<double>(j, "grid_step", path);
  r.keep = field<int>(j, "keep", path);
  r.status = status_from(field<std::string>(j, "status", path), path);
  for (const Json& e : field<Json>(j, "smallest", path))
    r.smallest.emplace_back(field<double>(e, "threshold", path), field<long>(e, "scenario", path));
  for (const Json& e : field<Json>(j, "breaks", path))
    r.breaks.push_back({field<long>(e, "scenario", path), field<double>(e, "infeasible_mu", path),
                        field<double>(e, "feasible_mu", path)});
  r.refinements = field<long>(j, "refinements", path);
  r.refinement_levels = field<long>(j, "refinement_levels", path);
  // (Absent from the shard files of nadir before the shared bound: no shared bound was read.)
  r.shared_bound_rounds = j.contains("shared_bound_rounds") ? field<long>(j, "shared_bound_rounds", path) : 0;
  r.simulations = field<long long>(j, "simulations", path);
  r.scenario_steps = field<long long>(j, "scenario_steps", path);
  r.diverged = field<long long>(j, "diverged", path);
  r.solver_failures = field<long long>(j, "solver_failures", path);
  r.wall_seconds = field<double>(j, "wall_seconds", path);
  try {
    r.validate();
  } catch (const InputError& e) {
    throw InputError("'" + path + "': " + e.what());
  }
  return f;
}

bool is_bisect_shard_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  char c = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c))) {
  }
  if (c != '{') return false;
  try {
    const Json j = parse_file(path);
    return j.is_object() && j.contains("kind") && j["kind"] == kBisectShardKind;
  } catch (const InputError&) {
    return false;
  }
}

// ---- Shared bound ----------------------------------------------------------------------------

SharedBoundFile::SharedBoundFile(std::string path, std::string config_hash, engine::Shard shard)
    : path_(std::move(path)), hash_(std::move(config_hash)), shard_(shard) {
  const std::filesystem::path folder = std::filesystem::absolute(path_).parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec))
    throw InputError("--shared-bound '" + path_ + "': the folder " + folder.string() +
                     " does not exist (it must be on a file system every shard sees)");
  (void)read();  // refuses a file that is not this bisection's bound before any work is done
}

std::optional<long long> SharedBoundFile::read() const {
  std::ifstream in(path_, std::ios::binary);
  if (!in) {
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec)) return std::nullopt;  // no shard has written one yet
    throw InputError("--shared-bound '" + path_ + "': the file exists but cannot be read");
  }
  const std::string text = core::read_text_input(in, path_);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw InputError("--shared-bound '" + path_ + "' is not a nadir shared-bound file (not JSON): " +
                     "it is neither used nor overwritten; give a new path");
  }
  // Valid JSON: now with the checks nlohmann skips (a repeated key names key, path and line).
  j = sim::parse_checked_json(text, "--shared-bound '" + path_ + "'");
  if (!j.is_object() || !j.contains("kind") || j["kind"] != kSharedBoundKind)
    throw InputError("--shared-bound '" + path_ + "' is not a nadir shared-bound file (no \"kind\": \"" +
                     std::string(kSharedBoundKind) + "\"): it is neither used nor overwritten; give a new path");
  const std::string what = "shared bound '" + path_ + "'";
  if (field_of<int>(j, "format", what) != 1)
    throw InputError(what + ": format " + std::to_string(field_of<int>(j, "format", what)) + " is not known to this nadir (1)");
  const std::string hash = field_of<std::string>(j, "config_hash", what);
  if (hash != hash_)
    throw InputError("--shared-bound '" + path_ + "' belongs to another bisection (config " + hash + ", this run " +
                     hash_ + "): give each bisection its own bound file, or delete the old one before its shards start");
  const long long index = field_of<long long>(j, "index", what);
  if (index < 0) throw InputError(what + ": index " + std::to_string(index) + " must be ≥ 0");
  return index;
}

void SharedBoundFile::offer(long long index, double mu) {
  if (const auto current = read(); current && *current <= index) return;
  Json j;
  j["kind"] = kSharedBoundKind;
  j["format"] = 1;
  j["config_hash"] = hash_;
  j["index"] = index;
  j["threshold"] = mu;
  j["shard"] = std::to_string(shard_.index) + "/" + std::to_string(shard_.count);
  // The temporary file's name is unique per shard (shards of one array may share a pid on
  // different hosts), and in the bound's folder, so that rename replaces the file atomically.
  const std::string tmp = path_ + ".tmp-" + std::to_string(shard_.index) + "-of-" + std::to_string(shard_.count);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << j.dump() << "\n";
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw InputError("--shared-bound '" + path_ + "': cannot write " + tmp + " (folder not writable, disk full?)");
    }
  }
  if (std::rename(tmp.c_str(), path_.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw InputError("--shared-bound '" + path_ + "': rename of " + tmp + " failed");
  }
  ++writes_;
}

engine::SharedBound SharedBoundFile::exchange() {
  engine::SharedBound b;
  b.read = [this] { return read(); };
  b.offer = [this](long long index, double mu) { offer(index, mu); };
  return b;
}

std::string bisect_shard_text(const BisectShardFile& f, const std::string& path) {
  const engine::BisectShardResult& r = f.result;
  std::ostringstream out;
  out << "shard " << r.shard.index << "/" << r.shard.count << " of a bisection over Q = " << r.Q
      << " scenarios: " << r.checked << " checked, status " << engine::to_string(r.status) << "\n";
  if (!r.smallest.empty())
    out << "smallest threshold of this shard: μ = " << r.smallest.front().first << " p.u. (scenario "
        << r.smallest.front().second << "); " << r.smallest.size() << " kept for the merge\n";
  if (!r.breaks.empty())
    out << r.breaks.size() << " scenario(s) with a break in the feasible set seen by the refinement "
        << "(the merge withholds the convex bound)\n";
  out << r.simulations << " simulations, " << r.scenario_steps << " scenario-steps";
  if (r.shared_bound_rounds > 0)
    out << "; " << r.shared_bound_rounds << " rounds checked at the shared bound (another shard's, lower)";
  out << "\n";
  if (r.diverged > 0 || r.solver_failures > 0)
    out << "solver: " << r.diverged << " simulation(s) diverged and " << r.solver_failures
        << " CVODE run(s) failed, each counted as a violation (the merge warns about them)\n";
  if (path != "-") out << "shard file: " << path << " (merge: nadir merge SHARD FILES --json OUT)\n";
  return out.str();
}

}  // namespace nadir::report
