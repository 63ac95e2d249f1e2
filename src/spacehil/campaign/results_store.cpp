#include "spacehil/campaign/results_store.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace spacehil::campaign {
namespace fs = std::filesystem;
namespace {

std::string read_file(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_atomically(const fs::path& p, const std::string& text) {
  const fs::path tmp = p.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw ResultsStoreError("cannot write '" + tmp.string() + "'");
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) throw ResultsStoreError("cannot rename '" + tmp.string() + "' to '" + p.string() + "': " + ec.message());
}

}  // namespace

ResultsStore::ResultsStore(const Campaign& c, std::string dir, bool resume)
    : c_(c), dir_(std::move(dir)), header_(csv_header(c)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec || !fs::is_directory(dir_)) throw ResultsStoreError("--out: cannot create the folder '" + dir_ + "'");
  const fs::path d(dir_);
  const bool has = fs::exists(d / "results.csv") || fs::exists(d / "results.partial.csv");
  if (has && !resume)
    throw ResultsStoreError("'" + dir_ + "' already holds campaign results: give --resume to complete them, "
                            "or another --out");
  if (has) {
    check_same_campaign(dir_, "--resume");
    read_folder(dir_, rows_, wall_);
  } else {
    write_atomically(d / "campaign.yaml", c.text);
    write_atomically(d / "campaign_base.yaml", c.base_yaml);
  }
  partial_ = std::fopen((d / "results.partial.csv").string().c_str(), "a");
  if (partial_ == nullptr) throw ResultsStoreError("cannot open '" + (d / "results.partial.csv").string() + "' to append");
  if (std::ftell(partial_) == 0) std::fprintf(partial_, "%s,wall_time_s\n", header_.c_str());
  std::fflush(partial_);
}

void ResultsStore::check_same_campaign(const std::string& dir, const std::string& flag) const {
  const fs::path d(dir);
  if (read_file(d / "campaign.yaml") != c_.text)
    throw ResultsStoreError(flag + ": '" + (d / "campaign.yaml").string() +
                            "' differs from the campaign file given: the results belong to another campaign");
  if (read_file(d / "campaign_base.yaml") != c_.base_yaml)
    throw ResultsStoreError(flag + ": the base scenario differs from the one the results in '" + dir +
                            "' were made with");
}

void ResultsStore::read_folder(const std::string& dir, std::map<std::uint64_t, std::string>& rows,
                               std::map<std::uint64_t, double>& wall) const {
  const fs::path d(dir);
  read_table((d / "results.csv").string(), false, rows, wall);
  read_table((d / "results.partial.csv").string(), true, rows, wall);
  // Wall times of the runs already in results.csv.
  std::ifstream t(d / "timing.csv");
  std::string line;
  std::getline(t, line);
  while (std::getline(t, line)) {
    const auto f = csv_split(line);
    try {
      if (f.size() == 2 && rows.count(std::stoull(f[0])) && !wall.count(std::stoull(f[0])))
        wall[std::stoull(f[0])] = std::stod(f[1]);
    } catch (const std::exception&) {
    }
  }
}

std::size_t ResultsStore::merge_from(const std::string& other_dir) {
  const fs::path d(other_dir);
  if (!fs::exists(d / "results.csv") && !fs::exists(d / "results.partial.csv"))
    throw ResultsStoreError("merge: '" + other_dir + "' holds no campaign results");
  check_same_campaign(other_dir, "merge");
  std::map<std::uint64_t, std::string> rows;
  std::map<std::uint64_t, double> wall;
  read_folder(other_dir, rows, wall);
  std::size_t added = 0;
  for (const auto& [i, row] : rows) {
    const auto mine = rows_.find(i);
    if (mine != rows_.end()) {
      if (mine->second != row)
        throw ResultsStoreError("merge: run " + std::to_string(i) + " in '" + other_dir +
                                "' differs from the same run already merged: not the same build or campaign?");
      continue;
    }
    const auto w = wall.find(i);
    add_line(i, row, w == wall.end() ? 0.0 : w->second);
    ++added;
  }
  return added;
}

ResultsStore::~ResultsStore() {
  if (partial_ != nullptr) std::fclose(partial_);
}

void ResultsStore::read_table(const std::string& path, bool with_wall, std::map<std::uint64_t, std::string>& rows,
                              std::map<std::uint64_t, double>& wall) const {
  std::ifstream f(path, std::ios::binary);
  if (!f) return;
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::size_t pos = 0;
  bool header = true;
  const std::size_t want = csv_split(header_).size() + (with_wall ? 1 : 0);
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // a line cut by a kill: the run is done again
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (header) {
      header = false;
      if (line != header_ + (with_wall ? ",wall_time_s" : ""))
        throw ResultsStoreError("--resume: '" + path + "' has other columns than this campaign's table");
      continue;
    }
    const auto fields = csv_split(line);
    if (fields.size() != want) continue;
    std::uint64_t index = 0;
    try {
      index = std::stoull(fields[0]);
    } catch (const std::exception&) {
      continue;
    }
    if (with_wall) {
      const std::size_t cut = line.rfind(',');
      rows[index] = line.substr(0, cut);
      wall[index] = std::strtod(line.c_str() + cut + 1, nullptr);
    } else {
      rows[index] = line;
    }
  }
}

std::vector<std::uint64_t> ResultsStore::missing(std::uint64_t runs, std::uint64_t shard,
                                                 std::uint64_t shards) const {
  std::vector<std::uint64_t> m;
  for (std::uint64_t i = shard; i < runs; i += shards)
    if (!rows_.count(i)) m.push_back(i);
  return m;
}

void ResultsStore::add(const RunRecord& rec) { add_line(rec.index, csv_row(c_, rec), rec.wall_time); }

void ResultsStore::add_line(std::uint64_t index, const std::string& row, double wall_time) {
  const std::lock_guard lock(mutex_);
  rows_[index] = row;
  wall_[index] = wall_time;
  std::fprintf(partial_, "%s,%s\n", row.c_str(), format_number(wall_time).c_str());
  std::fflush(partial_);
}

void ResultsStore::write_table() {
  const std::lock_guard lock(mutex_);
  std::string table = header_ + "\n", timing = "index,wall_time_s\n";
  for (const auto& [i, row] : rows_) {
    table += row + "\n";
    const auto w = wall_.find(i);
    timing += std::to_string(i) + "," + format_number(w == wall_.end() ? 0.0 : w->second) + "\n";
  }
  const fs::path d(dir_);
  write_atomically(d / "results.csv", table);
  write_atomically(d / "timing.csv", timing);
  // Everything the partial file held is in results.csv now; start it afresh.
  std::fclose(partial_);
  partial_ = std::fopen((d / "results.partial.csv").string().c_str(), "w");
  if (partial_ == nullptr) throw ResultsStoreError("cannot rewrite '" + (d / "results.partial.csv").string() + "'");
  std::fprintf(partial_, "%s,wall_time_s\n", header_.c_str());
  std::fflush(partial_);
}

int ResultsTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  return -1;
}

ResultsTable read_results(const std::string& csv_path) {
  std::ifstream f(csv_path);
  if (!f) throw ResultsStoreError("cannot read '" + csv_path + "'");
  ResultsTable t;
  std::string line;
  if (!std::getline(f, line)) throw ResultsStoreError("'" + csv_path + "' is empty");
  t.columns = csv_split(line);
  while (std::getline(f, line)) {
    auto fields = csv_split(line);
    if (fields.size() == t.columns.size()) t.rows.push_back(std::move(fields));
  }
  return t;
}

}  // namespace spacehil::campaign
