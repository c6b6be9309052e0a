#pragma once
// The sharded bisection as files: one shard's run with its shard file (and, optionally, the bound
// file the shards share), and the merge of the shards' files into the whole answer. The command
// (`nadir bisect --shard I/N`, `--merge`, `nadir merge`) only checks its flags, calls these and
// writes what they return; the Python module can do the same. docs/scale.md describes the files.
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "nadir/engine/bisect.hpp"
#include "nadir/engine/bisect_shard.hpp"
#include "nadir/engine/problem.hpp"
#include "nadir/report/bisect_shard.hpp"

namespace nadir::report {

/// Where shard `shard` of `--json PATH` is written: engine::shard_path (PATH.shard-I-of-N.json,
/// or {shard} in PATH replaced by I, also for a single shard).
std::string bisect_shard_result_path(const std::string& json_path, const engine::Shard& shard);

/// What identifies the run in its shard file.
struct ShardRunInfo {
  std::string config_hash;           ///< bisect_config_hash of the run
  std::vector<std::string> command;  ///< the bisect arguments that rebuild the problem
  std::string shared_bound;          ///< the bound file the shards share; "" for none
};

/// Runs shard `shard` of the bisection (engine::bisect_shard), exchanging its bound through the
/// shared-bound file when one is named (SharedBoundFile: InputError, before any work, for a file
/// that is not a bound file of this configuration, or the shard's own result file `result_path`),
/// and returns the shard file's content (version, hash, command and working folder filled in).
BisectShardFile run_bisect_shard(const engine::Problem& problem, const engine::BisectOptions& options,
                                 const engine::Shard& shard, const ShardRunInfo& info,
                                 const std::string& result_path, const std::atomic<bool>* stop = nullptr,
                                 const std::function<void(long, long, double)>& progress = {});

/// The whole answer from the shards' files: each read (read_bisect_shard), checked as one
/// bisection split into shards (engine::check_shards: a missing or repeated shard first, the
/// likelier mistake) and against this run's configuration hash, then merged
/// (engine::merge_bisect_shards). InputError naming the file for anything that does not fit.
engine::BisectSummary merge_bisect_shard_files(const engine::Problem& problem, const engine::BisectOptions& options,
                                               const std::vector<std::string>& paths,
                                               const std::string& config_hash,
                                               const std::atomic<bool>* stop = nullptr);

}  // namespace nadir::report
