#pragma once
// A campaign's output folder: the results table written as runs finish and merged at the end,
// so that a killed campaign loses at most the runs that were running.
//
//   DIR/campaign.yaml         the campaign file as run (resume checks it is unchanged)
//   DIR/campaign_base.yaml    the base scenario with the overrides (likewise)
//   DIR/results.partial.csv   one line per finished run, appended and flushed in finishing order
//   DIR/results.csv           the table sorted by run index (written atomically: temp + rename)
//   DIR/timing.csv            index, wall time [s]: apart, as it differs from run to run
#include <cstdint>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/run.hpp"

namespace spacehil::campaign {

// The folder cannot be used (it holds another campaign, a file cannot be written): bad input.
class ResultsStoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ResultsStore {
 public:
  // Without resume the folder must hold no campaign results. With resume it must hold this
  // campaign's (same campaign file and base scenario); the runs it already has are done().
  ResultsStore(const Campaign& c, std::string dir, bool resume);
  ~ResultsStore();
  const std::string& dir() const { return dir_; }
  bool done(std::uint64_t index) const { return rows_.count(index) != 0; }
  std::size_t done_count() const { return rows_.size(); }
  // Indices not yet in the table, ascending (of those with index % shards == shard).
  std::vector<std::uint64_t> missing(std::uint64_t runs, std::uint64_t shard = 0, std::uint64_t shards = 1) const;
  // Thread-safe: the row is appended to the partial file and flushed.
  void add(const RunRecord& rec);
  void add_line(std::uint64_t index, const std::string& row, double wall_time);
  // Writes results.csv (sorted) and timing.csv atomically, then removes the partial file.
  void write_table();
  // Takes every run of another folder of the same campaign (a shard: --shard k/K): its
  // campaign file and base scenario must be this campaign's, and a run both folders hold must
  // have the same row. Returns how many runs were new here. Throws ResultsStoreError.
  std::size_t merge_from(const std::string& other_dir);
  const std::map<std::uint64_t, std::string>& rows() const { return rows_; }
  const std::string& header() const { return header_; }

 private:
  void check_same_campaign(const std::string& dir, const std::string& flag) const;
  void read_folder(const std::string& dir, std::map<std::uint64_t, std::string>& rows,
                   std::map<std::uint64_t, double>& wall) const;
  void read_table(const std::string& path, bool with_wall, std::map<std::uint64_t, std::string>& rows,
                  std::map<std::uint64_t, double>& wall) const;
  const Campaign& c_;
  std::string dir_, header_;
  std::mutex mutex_;
  std::map<std::uint64_t, std::string> rows_;
  std::map<std::uint64_t, double> wall_;
  std::FILE* partial_ = nullptr;
};

// Reads a results.csv (or a folder's): header and rows by index. Throws ResultsStoreError.
struct ResultsTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // sorted by index
  int column(const std::string& name) const;   // -1 when absent
};
ResultsTable read_results(const std::string& csv_path);

}  // namespace spacehil::campaign
