#include "campaign_command.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <vector>

#include "model_command.hpp"
#include "report_command.hpp"
#include "run_command.hpp"
#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/results_h5.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/campaign/runner.hpp"
#include "spacehil/campaign/statistics.hpp"

namespace spacehil::app {
namespace fs = std::filesystem;
namespace {

volatile bool g_campaign_interrupted = false;
extern "C" void on_campaign_sigint(int) { g_campaign_interrupted = true; }

// SIGTERM as SIGINT: what mpirun sends every rank on Ctrl-C (then SIGKILL 1 s later, OpenMPI's
// odls_base_sigkill_timeout) and a batch scheduler at a job's time limit.
struct SigintScope {
  void (*previous)(int) = std::signal(SIGINT, on_campaign_sigint);
  void (*previous_term)(int) = std::signal(SIGTERM, on_campaign_sigint);
  ~SigintScope() {
    std::signal(SIGINT, previous);
    std::signal(SIGTERM, previous_term);
  }
};

// /usr/bin/python3 -m spacehil_report.campaign DIR: the campaign's figure. Returns its status.
int draw_figure(const std::string& dir) {
  std::string python_dir;
  try {
    python_dir = report_python_dir();
  } catch (const std::exception&) {
    return -1;
  }
  const pid_t pid = fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    setenv("PYTHONPATH", python_dir.c_str(), 1);
    setenv("MPLBACKEND", "Agg", 1);
    static char python[] = "/usr/bin/python3";
    static char m[] = "-m";
    static char mod[] = "spacehil_report.campaign";
    std::vector<char*> argv{python, m, mod, const_cast<char*>(dir.c_str()), nullptr};
    execv(python, argv.data());
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string command_line(const CampaignCommandOptions& o) {
  return "spacehil campaign " + o.campaign_path + " --out " + o.out_dir;
}

// "k/K" -> (k, K), 0 <= k < K.
std::pair<std::uint64_t, std::uint64_t> parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  std::uint64_t k = 0, n = 0;
  try {
    std::size_t used = 0;
    if (slash == std::string::npos) throw std::invalid_argument("");
    k = std::stoull(s.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("");
    n = std::stoull(s.substr(slash + 1), &used);
    if (used != s.size() - slash - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw UsageError("--shard '" + s + "': expected k/K, e.g. 0/16 (task k of K, 0 <= k < K)");
  }
  if (n == 0 || k >= n) throw UsageError("--shard '" + s + "': k/K needs 0 <= k < K");
  return {k, n};
}

void finish(const campaign::Campaign& c, const CampaignCommandOptions& o, const campaign::ExecutionResult& r,
            std::uint64_t todo, std::ostream& out, std::ostream& err) {
  const fs::path dir(o.out_dir);
  const auto table = campaign::read_results((dir / "results.csv").string());
  const auto stats = campaign::campaign_statistics(c, table);
  const std::string text = campaign::statistics_text(c, stats, command_line(o));
  {
    std::ofstream f(dir / "summary.txt");
    f << text;
  }
  try {
    campaign::write_campaign_h5(c, table, (dir / "timing.csv").string(), stats, (dir / "campaign.h5").string());
  } catch (const campaign::ResultsStoreError& e) {
    err << "spacehil: warning: " << e.what() << " (results.csv holds the table)\n";
  }
  out << text;
  out << "results           " << (dir / "results.csv").string() << " (" << r.executed
      << (o.merging ? " runs merged, " : " runs made now, ")
      << (table.rows.size() - std::min<std::size_t>(table.rows.size(), r.executed)) << " from before), "
      << (dir / "campaign.h5").string() << "\n";
  if (!o.shard.empty())
    out << "shard             " << o.shard << ": " << table.rows.size() << " runs; 'spacehil campaign merge "
        << o.campaign_path << " --out DIR SHARD_DIR...' joins the shards\n";
  if (o.merging && table.rows.size() < c.runs)
    err << "spacehil: warning: " << c.runs - table.rows.size() << " of " << c.runs
        << " runs are in no shard; '" << command_line(o) << " --resume' makes them\n";
  if (!o.no_figure && !table.rows.empty()) {
    const int rc = draw_figure(o.out_dir);
    if (rc == 0)
      out << "figure            " << (dir / "campaign.png").string() << "\n";
    else
      err << "spacehil: warning: the campaign figure was not drawn (python exited with " << rc << ")\n";
  }
  if (r.interrupted)
    throw RunFailure("interrupted: " + std::to_string(table.rows.size()) + " of " + std::to_string(c.runs) +
                         " runs in the table; '" + command_line(o) + " --resume' makes the " +
                         std::to_string(c.runs - table.rows.size()) + " missing",
                     130);
  (void)todo;
}

void reproduce_run(const campaign::Campaign& c, const CampaignCommandOptions& o, std::ostream& out) {
  const std::uint64_t index = *o.run;
  if (index >= c.runs)
    throw UsageError("--run " + std::to_string(index) + ": the campaign has runs 0.." + std::to_string(c.runs - 1));
  const campaign::Design design = c.design();
  const fs::path dir = fs::path(o.out_dir) / "runs";
  std::error_code ec;
  fs::create_directories(dir, ec);
  const std::string yaml_path = (dir / (campaign::run_label(index) + ".yaml")).string();
  {
    std::ofstream f(yaml_path);
    f << campaign::run_scenario_yaml(c, campaign::run_input(c, design, index));
  }
  campaign::RunOptions ro;
  ro.write_log = true;
  ro.log_dir = dir.string();
  ro.interrupt = &g_campaign_interrupted;
  campaign::RunRecord r;
  {
    const SigintScope sigint;
    r = campaign::execute_run(c, design, index, ro);
  }
  const auto header = campaign::csv_split(campaign::csv_header(c));
  const auto row = campaign::csv_split(campaign::csv_row(c, r));
  for (std::size_t i = 0; i < header.size() && i < row.size(); ++i)
    out << std::left << std::setw(32) << header[i] << " " << row[i] << "\n";
  out << std::left << std::setw(32) << "wall_time_s" << " " << r.wall_time << "\n"
      << std::setw(32) << "scenario" << " " << yaml_path << "\n";
  if (!r.log_path.empty()) out << std::setw(32) << "log" << " " << r.log_path << "\n";
  if (r.interrupted) throw RunFailure("interrupted", 130);
  if (!r.pass) throw RunFailure("run " + std::to_string(index) + " failed: " + r.status + (r.reason.empty() ? "" : ": " + r.reason), 3);
}

void merge_shards(const campaign::Campaign& c, const CampaignCommandOptions& o, std::ostream& out,
                  std::ostream& err) {
  if (o.merge_dirs.empty()) throw UsageError("merge: give the shards' folders (SHARD_DIR...)");
  std::unique_ptr<campaign::ResultsStore> store;
  campaign::ExecutionResult r;
  try {
    store = std::make_unique<campaign::ResultsStore>(c, o.out_dir, true);
    for (const auto& d : o.merge_dirs) {
      if (!fs::is_directory(d)) throw UsageError("merge: '" + d + "' is not a folder");
      if (fs::equivalent(d, o.out_dir)) continue;
      r.executed += store->merge_from(d);
      // The kept logs come along (a shard keeps the logs of its own runs).
      std::error_code ec;
      const fs::path logs = fs::path(d) / "logs";
      if (fs::is_directory(logs)) {
        fs::create_directories(fs::path(o.out_dir) / "logs", ec);
        for (const auto& f : fs::directory_iterator(logs)) {
          const fs::path to = fs::path(o.out_dir) / "logs" / f.path().filename();
          if (!fs::exists(to)) fs::copy_file(f.path(), to, ec);
          if (ec) err << "spacehil: warning: cannot copy " << f.path().string() << ": " << ec.message() << "\n";
        }
      }
    }
    store->write_table();
  } catch (const campaign::ResultsStoreError& e) {
    throw UsageError(e.what());
  } catch (const fs::filesystem_error& e) {
    throw UsageError(std::string("merge: ") + e.what());
  }
  store.reset();
  finish(c, o, r, 0, out, err);
}

}  // namespace

CLI::App* add_campaign_command(CLI::App& app, CampaignCommandOptions& opts, std::ostream& out,
                               std::ostream& err) {
  CLI::App* cmd = app.add_subcommand("campaign", "many runs of a scenario with dispersed conditions (docs/campaigns.md)");
  // Not ->required(): `spacehil campaign merge ...` gives them to its own subcommand.
  cmd->add_option("campaign", opts.campaign_path, "campaign YAML file");
  cmd->add_option("--out", opts.out_dir, "output folder (results.csv, campaign.h5, summary.txt, logs/, the figure)");
  cmd->add_option("--workers", opts.workers, "worker threads (default: every core)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", opts.resume, "complete the campaign in --out: run only the missing runs");
  cmd->add_option("--run", opts.run, "reproduce run N alone: its scenario YAML and full log in DIR/runs/");
  cmd->add_flag("--mpi", opts.mpi, "distribute the runs over MPI ranks (mpirun -n N spacehil campaign ... --mpi)");
  cmd->add_flag("--quiet", opts.quiet, "no progress line");
  cmd->add_flag("--no-figure", opts.no_figure, "do not draw DIR/campaign.png");
  cmd->add_option("--shard", opts.shard,
                  "k/K: only the runs whose index % K == k (task k of a job array; join with 'campaign merge')");
  CLI::App* merge = cmd->add_subcommand(
      "merge", "join shards (--shard k/K folders) into one results table: spacehil campaign merge FILE --out DIR SHARD_DIR...");
  merge->add_option("campaign", opts.campaign_path, "campaign YAML file the shards ran")->required();
  merge->add_option("--out", opts.out_dir, "output folder of the merged campaign")->required();
  merge->add_option("shards", opts.merge_dirs, "the shards' output folders")->required();
  merge->add_flag("--no-figure", opts.no_figure, "do not draw DIR/campaign.png");
  merge->callback([&opts, &out, &err] {
    opts.merging = true;
    run_campaign_command(opts, out, err);
  });
  cmd->callback([&opts, &out, &err, merge] {
    if (merge->parsed()) return;
    if (opts.campaign_path.empty()) throw UsageError("campaign: the campaign file is required (spacehil campaign FILE --out DIR)");
    if (opts.out_dir.empty()) throw UsageError("campaign: --out DIR is required");
    run_campaign_command(opts, out, err);
  });
  return cmd;
}

void run_campaign_command(const CampaignCommandOptions& o, std::ostream& out, std::ostream& err) {
  campaign::Campaign c;
  try {
    c = campaign::load_campaign_file(o.campaign_path);
  } catch (const campaign::CampaignError& e) {
    throw UsageError(e.what());
  }
  g_campaign_interrupted = false;
  if (o.merging) {
    merge_shards(c, o, out, err);
    return;
  }
  std::uint64_t shard = 0, shards = 1;
  if (!o.shard.empty()) {
    if (o.run) throw UsageError("--shard k/K: not with --run (which makes one run)");
    std::tie(shard, shards) = parse_shard(o.shard);
  }
  if (o.run) {
    if (o.mpi || o.resume) throw UsageError("--run N reproduces one run: without --mpi and --resume");
    reproduce_run(c, o, out);
    return;
  }
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  campaign::ExecutionOptions eo;
  eo.workers = o.workers;
  eo.interrupt = &g_campaign_interrupted;
  if (tty)
    eo.progress = [&err](const campaign::Progress& p) {
      err << "\r" << campaign::progress_text(p) << "\033[K" << std::flush;
    };
  const SigintScope sigint;
  if (o.mpi) {
    if (!campaign::mpi_built()) throw UsageError("--mpi: this spacehil was built without MPI");
    campaign::mpi_init();
    if (campaign::mpi_rank() != 0) eo.progress = nullptr;
    const campaign::MpiResult r = campaign::run_mpi(c, o.out_dir, o.resume, eo, shard, shards);
    campaign::mpi_finalize();
    if (!r.coordinator) return;
    if (tty) err << "\n";
    if (!r.error.empty()) throw UsageError(r.error);
    out << "MPI               " << r.ranks << " ranks running runs (rank 0 also hands them out)\n";
    finish(c, o, r.result, 0, out, err);
    return;
  }
  std::unique_ptr<campaign::ResultsStore> store;
  try {
    store = std::make_unique<campaign::ResultsStore>(c, o.out_dir, o.resume);
  } catch (const campaign::ResultsStoreError& e) {
    throw UsageError(e.what());
  }
  const auto todo = store->missing(c.runs, shard, shards);
  const campaign::ExecutionResult r = campaign::run_local(c, *store, todo, eo);
  if (tty) err << "\n";
  store->write_table();
  store.reset();
  finish(c, o, r, todo.size(), out, err);
}

}  // namespace spacehil::app
