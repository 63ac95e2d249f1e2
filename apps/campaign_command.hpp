#pragma once
// `spacehil campaign CAMPAIGN.yaml --out DIR [--workers N] [--resume] [--run N] [--mpi]
// [--shard k/K]` and `spacehil campaign merge CAMPAIGN.yaml --out DIR SHARD_DIR...`: many runs
// of a scenario with dispersed conditions (campaign/, docs/campaigns.md).
// Exit codes: 0 the campaign ran (whatever its pass rate; --run N: the run passed), 2 bad input
// (campaign file, folder holding another campaign), 3 --run N failed a criterion, 130
// interrupted (the table holds the finished runs: --resume completes it).
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace spacehil::app {

struct CampaignCommandOptions {
  std::string campaign_path;
  std::string out_dir;
  int workers = 0;  // 0: every core
  bool resume = false;
  std::optional<std::uint64_t> run;  // reproduce one run
  bool mpi = false;
  bool quiet = false;
  bool no_figure = false;
  std::string shard;  // "k/K": only the runs with index % K == k (a job array's task)
  bool merging = false;
  std::vector<std::string> merge_dirs;  // merge: the shards' folders
};

CLI::App* add_campaign_command(CLI::App& app, CampaignCommandOptions& opts, std::ostream& out,
                               std::ostream& err);
void run_campaign_command(const CampaignCommandOptions& opts, std::ostream& out, std::ostream& err);

}  // namespace spacehil::app
