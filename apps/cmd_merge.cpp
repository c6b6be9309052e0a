// `nadir merge`: combines the tables of a sharded `nadir screen` into one, after checking that
// every file comes from the same configuration and that every point is there exactly once; or
// the shard files of a sharded `nadir bisect` into the whole answer (the shards' recorded
// bisect command is run again with --merge, in the folder it was given in: docs/scale.md).
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <algorithm>
#include <memory>

#include "commands.hpp"
#include "nadir/engine/screen.hpp"
#include "nadir/engine/error.hpp"
#include "nadir/report/bisect_shard.hpp"
#include "nadir/report/screen.hpp"
#include "output.hpp"

namespace nadir::app {

namespace {

struct MergeFlags {
  std::vector<std::string> files;
  std::string out;
  std::string json;
  bool quiet = false;
};

// Bisect shards: `nadir bisect <the shards' command> --merge FILES [--json J] [--quiet]`, run from
// the shards' working folder (paths given here made absolute first). Returns only on failure.
int merge_bisect_shards(const MergeFlags& f) {
  namespace fs = std::filesystem;
  if (!f.out.empty())
    throw CLI::ValidationError("--out", "bisect shards merge into a bisect result: use --json PATH (--out is for screen tables)");
  const report::BisectShardFile first = report::read_bisect_shard(f.files.front());
  for (const auto& path : f.files) {
    const report::BisectShardFile other = report::read_bisect_shard(path);
    if (other.command != first.command || other.cwd != first.cwd)
      throw engine::InputError("'" + path + "' and '" + f.files.front() +
                               "' record different bisect commands: shards of different runs");
  }
  std::vector<std::string> args = {"nadir", "bisect"};
  args.insert(args.end(), first.command.begin(), first.command.end());
  args.push_back("--merge");
  for (const auto& path : f.files) args.push_back(fs::absolute(path).string());
  if (!f.json.empty()) {
    args.push_back("--json");
    args.push_back(f.json == "-" ? f.json : fs::absolute(f.json).string());
  }
  if (f.quiet) args.push_back("--quiet");
  std::error_code ec;
  fs::current_path(first.cwd, ec);
  if (ec)
    throw engine::InputError("cannot enter the shards' working folder '" + first.cwd + "' (" + ec.message() +
                             "): their command's relative paths are relative to it");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  ::execv("/proc/self/exe", argv.data());
  throw std::runtime_error(std::string("cannot run nadir bisect for the merge: ") + std::strerror(errno));
}

int run_merge(MergeFlags& f) {
  const long shards = std::count_if(f.files.begin(), f.files.end(), report::is_bisect_shard_file);
  if (shards > 0 && shards < static_cast<long>(f.files.size()))
    throw engine::InputError("a mix of bisect shard files and screen tables: merge one kind at a time");
  if (shards > 0) return merge_bisect_shards(f);
  if (f.out.empty()) throw CLI::ValidationError("--out", "merging screen tables needs --out PATH");
  std::vector<std::pair<std::string, std::string>> tables_in;
  for (const auto& file : f.files) tables_in.emplace_back("shard", file);
  check_outputs_first({{"--out", f.out}, {"--json", f.json}}, nullptr, tables_in);
  std::vector<std::pair<std::string, engine::Table>> tables;
  for (const auto& file : f.files) {
    engine::Table t = engine::read_table(file);
    if (t.dropped_partial_line)
      print_warnings({"'" + file + "': the last row was cut short (a killed run) and is ignored"});
    tables.emplace_back(file, std::move(t));
  }
  const engine::Table merged = engine::merge_tables(tables);
  write_text_atomic(f.out, engine::table_text(merged));
  if (!f.json.empty()) write_text_atomic(f.json, report::json_text(with_logged_warnings(report::merge_json(f.files, merged))));
  if (!f.quiet && f.out != "-" && f.json != "-") std::cout << report::merge_text(f.files, merged, f.out);
  return kExitOk;
}

}  // namespace

Runner add_merge_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "merge", "Combine the shards of `nadir screen` (tables) or `nadir bisect` (JSON) into the whole answer");
  auto f = std::make_shared<MergeFlags>();
  cmd->add_option("files", f->files, "Shard files: table CSVs of nadir screen, or JSON of nadir bisect --shard")
      ->required();
  cmd->add_option("--out", f->out, "Merged table CSV (or - for stdout); screen tables only");
  cmd->add_option("--json", f->json, "Also write the merged result as JSON to PATH, or - for stdout");
  cmd->add_flag("--quiet", f->quiet, "No summary line");
  return [f] { return with_json_on_error("merge", f->json, [&] { return run_merge(*f); }); };
}

}  // namespace nadir::app
