#pragma once
// The file one shard of a sharded `nadir bisect --shard I/N` writes, and its reader for the merge
// (engine/include/nadir/engine/bisect_shard.hpp; docs/scale.md documents the format).
//
// A JSON object: {"kind": "nadir-bisect-shard", "format": 1, "version", "config_hash",
// "command": [the bisect arguments without --shard, --json, --plot, --quiet, --threads],
// "cwd": the working folder they were given in, "shard": {"index", "count"}, "Q", "checked",
// "mu_max", "grid_step", "keep", "status", "smallest": [{"scenario", "threshold"}, …] (the shard's
// keep smallest, lexicographic), "breaks": [{"scenario", "infeasible_mu", "feasible_mu"}, …] (the
// refinement's, BisectSummary::breaks), "refinements", "refinement_levels", "shared_bound_rounds",
// "simulations", "scenario_steps", "diverged", "solver_failures", "wall_seconds"}.
// Thresholds are written as JSON numbers in their shortest round-trip form: read back, they are
// the same doubles.
#include <optional>
#include <string>
#include <vector>

#include "nadir/engine/bisect_shard.hpp"
#include "nadir/report/common.hpp"

namespace nadir::report {

inline constexpr const char* kBisectShardKind = "nadir-bisect-shard";

/// A shard file's content.
struct BisectShardFile {
  engine::BisectShardResult result;
  std::string version;               ///< nadir version and commit that wrote it
  std::string config_hash;           ///< bisect_config_hash of the run
  std::vector<std::string> command;  ///< the bisect arguments that rebuild the problem
  std::string cwd;                   ///< where they were given
};

/// 16 hex digits identifying everything a bisection's answer depends on (engine::config_text of
/// the problem and the bisection options, without a point set; threads, batch size, shard and
/// output paths excluded), prefixed with the kind so that a screen's hash never matches.
std::string bisect_config_hash(const engine::ProblemOptions& problem, const engine::BisectOptions& options,
                               const std::string& build);

Json bisect_shard_json(const BisectShardFile& file);

/// Reads a shard file. InputError naming the file and the field for anything missing, of the wrong
/// type or inconsistent (BisectShardResult::validate).
BisectShardFile read_bisect_shard(const std::string& path);

/// True when the file at `path` is a JSON object whose "kind" is kBisectShardKind (false for a
/// CSV table, unreadable files included: the caller's reader then names the problem).
bool is_bisect_shard_file(const std::string& path);

inline constexpr const char* kSharedBoundKind = "nadir-bisect-bound";

/// The shared-bound file of `nadir bisect --shard I/N --shared-bound FILE` (docs/scale.md, "Shared
/// bound"): a JSON object {"kind": "nadir-bisect-bound", "format": 1, "config_hash", "index" (grid
/// index j of the bound), "threshold" (μ_j = j·h, p.u.), "shard" ("I/N" of the writer)}. A shard
/// reads it once per round and replaces it (a temporary file in the same folder, then rename, so a
/// reader sees the old or the new file, never half of one) when its own bound drops below the
/// file's. Two shards writing at once may leave the higher of their two values for a while; that
/// costs pruning only: every value ever written is a valid bound, and the answer never depends on
/// which one a shard saw.
class SharedBoundFile {
 public:
  /// InputError when `path` exists but is not a bound file of this configuration (it is then
  /// neither used nor overwritten), or its folder does not exist.
  SharedBoundFile(std::string path, std::string config_hash, engine::Shard shard);
  /// The file's bound; none while no shard has written one. InputError as the constructor.
  std::optional<long long> read() const;
  /// Writes index j (μ_j = mu p.u.) unless the file already holds j or lower.
  void offer(long long index, double mu);
  /// The callbacks for engine::bisect_shard, bound to this object (which must outlive them).
  engine::SharedBound exchange();
  long writes() const { return writes_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string hash_;
  engine::Shard shard_;
  long writes_ = 0;
};

/// The human summary of a shard run (a few lines ending in '\n').
std::string bisect_shard_text(const BisectShardFile& file, const std::string& path);

}  // namespace nadir::report
