#include "spacehil/campaign/results_h5.hpp"

#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <vector>

#include "spacehil/io/run_log.hpp"
#include "spacehil/io/hdf5_id.hpp"
#include "spacehil/util/clock.hpp"

namespace spacehil::campaign {
namespace fs = std::filesystem;
namespace {

using H5 = io::detail::Id;  // closes an HDF5 id of any kind

// No HDF5 error stack printed on stderr while this lives (its errors become ours).
struct Quiet {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~Quiet() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

class Writer {
 public:
  explicit Writer(std::string path) : path_(std::move(path)) {}
  void fail(const std::string& what) const {
    throw ResultsStoreError("cannot write '" + path_ + "': " + what);
  }
  void string_attr(hid_t obj, const std::string& name, const std::string& value) const {
    H5 type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), value.size() + 1);
    H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    H5 space(H5Screate(H5S_SCALAR));
    H5 a(H5Acreate2(obj, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT));
    if (!a.ok() || H5Awrite(a.get(), type.get(), value.c_str()) < 0) fail("attribute " + name);
  }
  void double_attr(hid_t obj, const std::string& name, double v) const {
    H5 space(H5Screate(H5S_SCALAR));
    H5 a(H5Acreate2(obj, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT));
    if (!a.ok() || H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) fail("attribute " + name);
  }
  void u64_attr(hid_t obj, const std::string& name, std::uint64_t v) const {
    H5 space(H5Screate(H5S_SCALAR));
    H5 a(H5Acreate2(obj, name.c_str(), H5T_STD_U64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT));
    if (!a.ok() || H5Awrite(a.get(), H5T_NATIVE_UINT64, &v) < 0) fail("attribute " + name);
  }
  // A 1-D (or rows x cols) dataset; n = 0 is a valid empty dataset.
  hid_t dataset(hid_t parent, const std::string& name, hid_t file_t, hid_t mem_t, const void* data,
                hsize_t rows, hsize_t cols, const std::string& description) const {
    const hsize_t dims[2] = {rows, cols};
    H5 space(H5Screate_simple(cols > 0 ? 2 : 1, dims, nullptr));
    // Names hold '.' and '[]' (key paths); '/' would make groups, which no key path has.
    const hid_t d = H5Dcreate2(parent, name.c_str(), file_t, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d < 0) fail("dataset " + name);
    if (rows > 0 && H5Dwrite(d, mem_t, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
      H5Dclose(d);
      fail("dataset " + name);
    }
    if (!description.empty()) string_attr(d, "description", description);
    return d;
  }
  void doubles(hid_t parent, const std::string& name, const std::vector<double>& v, const std::string& desc) const {
    H5 d(dataset(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size(), 0, desc));
  }
  void u64s(hid_t parent, const std::string& name, const std::vector<std::uint64_t>& v, const std::string& desc) const {
    H5 d(dataset(parent, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, v.data(), v.size(), 0, desc));
  }
  void u8s(hid_t parent, const std::string& name, const std::vector<std::uint8_t>& v, const std::string& desc) const {
    H5 d(dataset(parent, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, v.data(), v.size(), 0, desc));
  }
  void strings(hid_t parent, const std::string& name, const std::vector<std::string>& v, const std::string& desc) const {
    H5 type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    std::vector<const char*> p;
    for (const auto& s : v) p.push_back(s.c_str());
    H5 d(dataset(parent, name, type.get(), type.get(), p.data(), v.size(), 0, desc));
  }
  void matrix(hid_t parent, const std::string& name, const std::vector<std::vector<double>>& m,
              const std::vector<std::string>& rows, const std::vector<std::string>& cols, const std::string& desc) const {
    std::vector<double> flat;
    for (const auto& r : m) flat.insert(flat.end(), r.begin(), r.end());
    if (cols.empty()) return;  // no inputs: nothing to relate
    H5 d(dataset(parent, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, flat.data(), m.size(), cols.size(), desc));
    std::string r, c;
    for (const auto& x : rows) r += (r.empty() ? "" : ",") + x;
    for (const auto& x : cols) c += (c.empty() ? "" : ",") + x;
    string_attr(d.get(), "rows", r);
    string_attr(d.get(), "columns", c);
  }

 private:
  std::string path_;
};

// A group that lists its members in the order they were written (h5py iterates it so).
hid_t ordered_group(const Writer& w, hid_t parent, const char* name) {
  H5 gcpl(H5Pcreate(H5P_GROUP_CREATE));
  H5Pset_link_creation_order(gcpl.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED);
  const hid_t g = H5Gcreate2(parent, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT);
  if (g < 0) w.fail(std::string("group ") + name);
  return g;
}

std::string joined(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

std::string dispersion_text(const Dispersion& d) {
  std::string s = std::string(to_string(d.distribution.kind)) + " (" + d.key + ")";
  s += d.apply == Apply::Add ? ", added to the base value" : d.apply == Apply::Scale ? ", times the base value" : "";
  return s;
}

}  // namespace

void write_campaign_h5(const Campaign& c, const ResultsTable& t, const std::string& timing_csv,
                       const CampaignStatistics& stats, const std::string& path) {
  const Quiet quiet;
  const Writer w(path);
  const std::string tmp = path + ".tmp";
  std::map<std::uint64_t, double> wall;
  {
    std::ifstream f(timing_csv);
    std::string line;
    std::getline(f, line);
    while (std::getline(f, line)) {
      const auto fields = csv_split(line);
      if (fields.size() == 2) {
        try {
          wall[std::stoull(fields[0])] = table_number(fields[1]);
        } catch (const std::exception&) {
        }
      }
    }
  }
  {
    H5 fapl(H5Pcreate(H5P_FILE_ACCESS));
    H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V110, H5F_LIBVER_V110);  // HDF5 1.10 readers (MATLAB)
    H5 file(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()));
    if (!file.ok()) throw ResultsStoreError("cannot create '" + tmp + "'");
    const hid_t root = file.get();
    auto col = [&](const std::string& name) { return t.column(name); };
    auto text_column = [&](const std::string& name) {
      std::vector<std::string> v;
      const int k = col(name);
      for (const auto& r : t.rows) v.push_back(k < 0 ? "" : r[static_cast<std::size_t>(k)]);
      return v;
    };
    auto number_column = [&](const std::string& name) {
      std::vector<double> v;
      for (const auto& s : text_column(name)) v.push_back(table_number(s));
      return v;
    };
    auto flag_column = [&](const std::string& name) {
      std::vector<std::uint8_t> v;
      for (const auto& s : text_column(name)) v.push_back(s == "1" ? 1 : 0);
      return v;
    };
    std::vector<std::uint64_t> index, seed;
    std::vector<double> wall_s;
    for (const auto& s : text_column("index")) {
      index.push_back(std::stoull(s));
      const auto it = wall.find(index.back());
      wall_s.push_back(it == wall.end() ? std::numeric_limits<double>::quiet_NaN() : it->second);
    }
    for (const auto& s : text_column("seed")) seed.push_back(std::stoull(s));

    w.string_attr(root, "format", "spacehil-campaign");
    w.u64_attr(root, "format_version", kCampaignH5FormatVersion);
    w.string_attr(root, "campaign_name", c.name);
    w.string_attr(root, "campaign_description", c.description);
    w.string_attr(root, "campaign_file", c.source);
    w.string_attr(root, "campaign_yaml", c.text);
    w.string_attr(root, "base", c.base);
    w.string_attr(root, "base_scenario_yaml", c.base_yaml);
    w.u64_attr(root, "seed", c.seed);
    w.string_attr(root, "sampling", to_string(c.sampling));
    w.u64_attr(root, "runs", c.runs);
    w.u64_attr(root, "rows", t.rows.size());
    w.double_attr(root, "time_limit_s", c.time_limit_s);
    std::vector<std::string> crit, crit_cols, outcomes;
    for (const auto& k : c.criteria) {
      crit.push_back(k.text);
      crit_cols.push_back(k.column);
    }
    for (int o = 0; o < kOutcomeCount; ++o) outcomes.push_back(outcome_name(static_cast<Outcome>(o)));
    w.string_attr(root, "criteria", joined(crit, "; "));
    w.string_attr(root, "input_columns", joined(c.input_columns, ","));
    w.string_attr(root, "outcome_columns", joined(outcomes, ","));
    w.string_attr(root, "criterion_columns", joined(crit_cols, ","));
    const auto versions = io::run_log_versions();
    for (const char* k : {"spacehil_version", "hdf5_version"})
      if (versions.count(k)) w.string_attr(root, k, versions.at(k));
    w.string_attr(root, "created_utc", utc_timestamp());

    w.u64s(root, "index", index, "run index (0-based): spacehil campaign FILE --out DIR --run N reproduces it");
    w.u64s(root, "seed", seed, "the run's scenario seed (from the campaign seed and the index)");
    w.strings(root, "status", text_column("status"),
              "completed | robot_lost | robot_fault | controller_fault | timeout | invalid_scenario | error");
    w.strings(root, "reason", text_column("reason"), "why a run did not complete (empty when it did)");
    w.u8s(root, "pass", flag_column("pass"), "1: the run passed every criterion");
    w.doubles(root, "wall_time_s", wall_s, "wall time of the run [s] (NaN where unknown)");
    {
      H5 g(ordered_group(w, root, "inputs"));
      for (const auto& d : c.dispersions)
        for (const auto& p : d.paths) w.doubles(g.get(), p, number_column(p), dispersion_text(d));
    }
    {
      H5 g(ordered_group(w, root, "outcomes"));
      for (const auto& o : outcomes) w.doubles(g.get(), o, number_column(o), "outcome (docs/campaigns.md)");
    }
    {
      H5 g(ordered_group(w, root, "criteria"));
      for (const auto& k : c.criteria) w.u8s(g.get(), k.column, flag_column(k.column), k.text);
    }
    {
      H5 g(ordered_group(w, root, "statistics"));
      w.u64_attr(g.get(), "runs", stats.runs);
      w.u64_attr(g.get(), "passed", stats.passed);
      w.double_attr(g.get(), "pass_probability",
                    stats.runs ? static_cast<double>(stats.passed) / static_cast<double>(stats.runs)
                               : std::numeric_limits<double>::quiet_NaN());
      w.double_attr(g.get(), "pass_ci_low", stats.pass_low);
      w.double_attr(g.get(), "pass_ci_high", stats.pass_high);
      w.string_attr(g.get(), "pass_ci", "95 % Wilson score interval");
      std::vector<double> p05, p50, p95, mx;
      for (const auto& o : stats.outcomes) {
        p05.push_back(o.p05);
        p50.push_back(o.p50);
        p95.push_back(o.p95);
        mx.push_back(o.max);
      }
      w.doubles(g.get(), "p05", p05, "5th percentile of each outcome (completed runs), outcome_columns order");
      w.doubles(g.get(), "p50", p50, "median of each outcome (completed runs)");
      w.doubles(g.get(), "p95", p95, "95th percentile of each outcome (completed runs)");
      w.doubles(g.get(), "max", mx, "largest value of each outcome (completed runs)");
      w.matrix(g.get(), "spearman", stats.spearman_matrix, stats.matrix_rows, c.input_columns,
               "Spearman rank correlation of each outcome (row) with each input (column)");
      w.matrix(g.get(), "first_order", stats.first_order_matrix, stats.matrix_rows, c.input_columns,
               "first-order variance-based index Var(E[Y|X])/Var(Y) from the campaign's samples "
               "(equal-count classes of X, omega-squared bias correction)");
      if (!stats.saltelli.empty()) {
        // One matrix per estimate and bound: rows as above, columns the factors.
        const std::pair<const char*, double SaltelliIndex::*> parts[] = {
            {"saltelli_first_order", &SaltelliIndex::first}, {"saltelli_first_order_low", &SaltelliIndex::first_low},
            {"saltelli_first_order_high", &SaltelliIndex::first_high}, {"saltelli_total", &SaltelliIndex::total},
            {"saltelli_total_low", &SaltelliIndex::total_low}, {"saltelli_total_high", &SaltelliIndex::total_high}};
        for (const auto& [name, member] : parts) {
          std::vector<std::vector<double>> m;
          for (const auto& row : stats.saltelli) {
            m.emplace_back();
            for (const auto& x : row) m.back().push_back(x.*member);
          }
          w.matrix(g.get(), name, m, stats.matrix_rows, c.factor_names,
                   "Saltelli design: first-order (Saltelli 2010) and total-effect (Jansen 1999) index of each "
                   "outcome (row) for each factor (column), and the 95 % bootstrap bounds");
        }
      }
    }
    if (H5Fflush(root, H5F_SCOPE_GLOBAL) < 0) w.fail("flush");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw ResultsStoreError("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

bool is_campaign_h5(const std::string& path) {
  const Quiet quiet;
  if (H5Fis_hdf5(path.c_str()) <= 0) return false;
  H5 file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT));
  if (!file.ok() || H5Aexists(file.get(), "format") <= 0) return false;
  H5 a(H5Aopen(file.get(), "format", H5P_DEFAULT));
  H5 type(H5Aget_type(a.get()));
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0) return false;
  std::string v(H5Tget_size(type.get()), '\0');
  if (H5Aread(a.get(), type.get(), v.data()) < 0) return false;
  return std::string(v.c_str()) == "spacehil-campaign";
}

}  // namespace spacehil::campaign
