#pragma once
// Reading run logs (io/run_log.hpp) back, and exporting them as CSV.
#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace spacehil::io {

// A file that cannot be read as a run log; the message names the file (and the dataset).
class RunLogError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct RunLog {
  std::string path;
  // True only when the writer closed the file (attribute complete=1) and every dataset was
  // read in full with record_count rows.
  bool complete = false;
  // The file is shorter than its own metadata says (copied in part, disk full): only rows
  // stored inside the file are returned.
  bool truncated = false;
  std::size_t records = 0;  // rows of every dataset below (the common readable length)
  int n_joints = 0;
  // The system's end effectors (root attributes n_end_effectors, end_effectors; logs of one
  // end effector, and those written before 2026-12-22, have neither: 1 and empty). With more
  // than one, r_ees_ine and its kin hold all of them, 3 columns each, in this order.
  int n_end_effectors = 1;
  std::vector<std::string> end_effectors;
  std::string scenario_name;
  std::string scenario_yaml;
  std::map<std::string, std::string> strings;  // all string attributes of the root group
  std::map<std::string, double> numbers;       // all numeric attributes of the root group
  std::map<std::string, double> summary;       // summary_<key> attributes, without the prefix
  // Datasets by name: 1-D ones in `scalars`, 2-D ones ([records x columns]) in `arrays`.
  std::map<std::string, std::vector<double>> scalars;
  std::map<std::string, Eigen::MatrixXd> arrays;
  std::map<std::string, std::string> units;  // "unit" attribute per dataset
  // Datasets stored as float32 (their values above are those floats, exactly, as doubles).
  std::set<std::string> single_precision;
  // Why the log is not complete, datasets that could not be read, rows dropped to align the
  // datasets: one sentence each.
  std::vector<std::string> warnings;

  // Throw RunLogError naming the file and the dataset when absent.
  const std::vector<double>& scalar(const std::string& name) const;
  const Eigen::MatrixXd& array(const std::string& name) const;
  bool has(const std::string& name) const { return scalars.count(name) || arrays.count(name); }
};

// Reads every dataset and root attribute of a run log. Throws RunLogError (message naming the
// file, and the dataset where one is at fault) for: a missing file, a file that is not HDF5,
// an HDF5 file that is not a run log, a run log lacking one of the LogRecord datasets, a
// dataset of the wrong shape or type. An incomplete (crashed, killed) or truncated file is no
// error: what it holds is returned with complete = false and the reasons in `warnings`.
// `datasets` not empty: the attributes and only those datasets (e.g. {"t"}: a log's span without
// reading an hour of records).
RunLog read_run_log(const std::string& path, const std::vector<std::string>& datasets = {});

// Writes `dir`/timing.csv, joints.csv, satellite.csv, end_effector.csv, control.csv (one row
// per record; first column t [s], timing.csv starts with cycle; header "name [unit]", array
// columns name_label, e.g. theta_measured_1, r_s_ine_x; float32 datasets in the shortest form
// that reads back as the same float), attributes.csv (name,value of every
// root attribute except the scenario) and scenario.yaml. Creates `dir` if needed. Numbers in
// shortest round-trip form. Throws std::runtime_error naming the file on I/O errors.
void export_csv(const RunLog& log, const std::string& dir);

// The CSV files export_csv() writes, in order (without scenario.yaml and attributes.csv).
std::vector<std::string> csv_group_names();

}  // namespace spacehil::io
