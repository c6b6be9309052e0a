#include "nadir/report/bisect_runs.hpp"

#include <filesystem>
#include <optional>
#include <system_error>

#include "nadir/engine/error.hpp"
#include "nadir/engine/screen.hpp"

namespace nadir::report {

std::string bisect_shard_result_path(const std::string& json_path, const engine::Shard& shard) {
  std::string path = engine::shard_path(json_path, shard);
  if (const auto brace = path.find("{shard}"); brace != std::string::npos)  // one shard: shard_path keeps it
    path.replace(brace, 7, std::to_string(shard.index));
  return path;
}

BisectShardFile run_bisect_shard(const engine::Problem& problem, const engine::BisectOptions& options,
                                 const engine::Shard& shard, const ShardRunInfo& info,
                                 const std::string& result_path, const std::atomic<bool>* stop,
                                 const std::function<void(long, long, double)>& progress) {
  std::optional<SharedBoundFile> bound;
  engine::SharedBound exchange;
  if (!info.shared_bound.empty()) {
    std::error_code ec;
    if (std::filesystem::weakly_canonical(info.shared_bound, ec) == std::filesystem::weakly_canonical(result_path, ec))
      throw engine::OptionError("--shared-bound: the bound file must not be the shard's own result file '" +
                                result_path + "'");
    bound.emplace(info.shared_bound, info.config_hash, shard);
    exchange = bound->exchange();
  }
  BisectShardFile file;
  file.result = engine::bisect_shard(problem, options, shard, stop, progress, bound ? &exchange : nullptr);
  file.version = version_string();
  file.config_hash = info.config_hash;
  file.command = info.command;
  file.cwd = std::filesystem::current_path().string();
  return file;
}

engine::BisectSummary merge_bisect_shard_files(const engine::Problem& problem, const engine::BisectOptions& options,
                                               const std::vector<std::string>& paths,
                                               const std::string& config_hash, const std::atomic<bool>* stop) {
  std::vector<BisectShardFile> files;
  std::vector<engine::BisectShardResult> shards;
  for (const auto& path : paths) {
    files.push_back(read_bisect_shard(path));
    shards.push_back(files.back().result);
  }
  engine::check_shards(shards, paths, options, problem.Q);  // a missing or repeated shard first: the likelier mistake
  for (std::size_t k = 0; k < files.size(); ++k)
    if (files[k].config_hash != config_hash)
      throw engine::InputError("'" + paths[k] + "' is a shard of another configuration (config " +
                               files[k].config_hash + ", this run " + config_hash +
                               "): the same nadir build, problem and bisection flags are needed");
  return engine::merge_bisect_shards(problem, options, shards, stop);
}

}  // namespace nadir::report
