#include "spacehil/campaign/campaign_file.hpp"

#include <yaml-cpp/yaml.h>

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "spacehil/campaign/random.hpp"
#include "spacehil/io/scenario_yaml.hpp"

namespace spacehil::campaign {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string format_error(const std::string& source, int line, const std::string& key,
                         const std::string& reason) {
  std::string s = source.empty() ? std::string("<campaign>") : source;
  if (line > 0) s += ":" + std::to_string(line);
  s += ": ";
  if (!key.empty()) s += key + ": ";
  return s + reason;
}

// Shortest text that reads back as the same double (the scenario parser reads it).
std::string num(double x) {
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  return std::string(buf.data(), r.ptr);
}

constexpr std::array<const char*, kOutcomeCount> kOutcomeNames = {
    "final_position_error_m", "final_orientation_error_rad", "time_to_converge_s",
    "max_position_error_m",   "satellite_drift_m",           "satellite_rotation_rad",
    "velocity_limited_cycles", "joint_limit_cycles",          "long_iterations",
    "dropped_commands",       "delayed_commands",            "cycles",
    "simulated_time_s",       "capture_success",             "time_to_grasp_s",
    "residual_rate_rad_s",    "attitude_excursion_rad",      "detumble_torque_ratio",
};

// ---- YAML trees by key path -----------------------------------------------------------------

std::optional<YAML::Node> lookup(const YAML::Node& root, const std::vector<PathSegment>& segs) {
  YAML::Node cur = root;
  for (const auto& s : segs) {
    if (!cur.IsDefined() || cur.IsNull()) return std::nullopt;
    if (s.key.empty()) {
      if (!cur.IsSequence() || s.index >= static_cast<int>(cur.size())) return std::nullopt;
      YAML::Node next = cur[static_cast<std::size_t>(s.index)];
      cur.reset(next);
    } else {
      if (!cur.IsMap()) return std::nullopt;
      const YAML::Node& ccur = cur;
      YAML::Node next = ccur[s.key];
      if (!next.IsDefined()) return std::nullopt;
      cur.reset(next);
    }
  }
  return cur;
}

// Writes `value` at the path, creating the mappings on the way; an index must exist.
void set_at(YAML::Node root, const std::vector<PathSegment>& segs, const YAML::Node& value) {
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < segs.size(); ++i) {
    const auto& s = segs[i];
    if (s.key.empty()) {
      YAML::Node next = cur[static_cast<std::size_t>(s.index)];
      cur.reset(next);
    } else {
      if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
      if (!cur[s.key].IsDefined() || cur[s.key].IsNull()) cur[s.key] = YAML::Node(YAML::NodeType::Map);
      YAML::Node next = cur[s.key];
      cur.reset(next);
    }
  }
  const auto& last = segs.back();
  if (last.key.empty())
    cur[static_cast<std::size_t>(last.index)] = value;
  else {
    if (cur.IsNull()) cur = YAML::Node(YAML::NodeType::Map);
    cur[last.key] = value;
  }
}

void erase_at(YAML::Node root, const std::vector<PathSegment>& segs) {
  std::vector<PathSegment> parent(segs.begin(), segs.end() - 1);
  auto p = parent.empty() ? std::optional<YAML::Node>(root) : lookup(root, parent);
  if (p && p->IsMap()) p->remove(segs.back().key);
}

std::string path_text(const std::vector<PathSegment>& segs) {
  std::string s;
  for (const auto& g : segs) {
    if (g.key.empty())
      s += "[" + std::to_string(g.index) + "]";
    else
      s += (s.empty() ? "" : ".") + g.key;
  }
  return s;
}

// theta_deg <-> theta_rad, velocity_limit_deg_s <-> velocity_limit_rad_s; "" when none.
std::string twin_key(const std::string& k, double* factor_to_twin) {
  auto ends = [&](const std::string& suffix) {
    return k.size() > suffix.size() && k.compare(k.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  auto swap_suffix = [&](const std::string& from, const std::string& to) {
    return k.substr(0, k.size() - from.size()) + to;
  };
  if (ends("_deg")) { *factor_to_twin = kDeg; return swap_suffix("_deg", "_rad"); }
  if (ends("_rad")) { *factor_to_twin = 1.0 / kDeg; return swap_suffix("_rad", "_deg"); }
  if (ends("_deg_s")) { *factor_to_twin = kDeg; return swap_suffix("_deg_s", "_rad_s"); }
  if (ends("_rad_s")) { *factor_to_twin = 1.0 / kDeg; return swap_suffix("_rad_s", "_deg_s"); }
  return "";
}

// A copy of a number or a list of numbers, multiplied by `factor` (converting a twin's units).
YAML::Node scaled_copy(const YAML::Node& n, double factor) {
  if (n.IsScalar()) return YAML::Node(num(n.as<double>() / factor));
  YAML::Node out(YAML::NodeType::Sequence);
  for (const auto& e : n) out.push_back(scaled_copy(e, factor));
  return out;
}

// ---- reading the campaign file ----------------------------------------------------------------

class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}
  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& reason) const {
    throw CampaignError(source_, line(n), key, reason);
  }
  [[noreturn]] void fail(int line, const std::string& key, const std::string& reason) const {
    throw CampaignError(source_, line, key, reason);
  }
  static int line(const YAML::Node& n) {
    if (!n.IsDefined()) return 0;
    const YAML::Mark m = n.Mark();
    return m.line >= 0 ? m.line + 1 : 0;
  }
  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!") fail(n, key, "must be a number");
    const std::string& s = n.Scalar();
    double x = 0.0;
    const char* b = s.data() + (s.size() > 0 && s[0] == '+' ? 1 : 0);
    const auto r = std::from_chars(b, s.data() + s.size(), x);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size()) fail(n, key, "must be a number, got '" + s + "'");
    if (!std::isfinite(x)) fail(n, key, "must be finite, got '" + s + "'");
    return x;
  }
  std::uint64_t integer(const YAML::Node& n, const std::string& key, std::uint64_t lo) const {
    if (!n.IsDefined() || !n.IsScalar() || n.Tag() == "!") fail(n, key, "must be an integer");
    const std::string& s = n.Scalar();
    std::uint64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (r.ec != std::errc() || r.ptr != s.data() + s.size())
      fail(n, key, "must be a non-negative integer, got '" + s + "'");
    if (v < lo) fail(n, key, "must be >= " + std::to_string(lo) + ", got " + s);
    return v;
  }
  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsDefined() || !n.IsScalar()) fail(n, key, "must be a string");
    return n.Scalar();
  }
  bool boolean(const YAML::Node& n, const std::string& key) const {
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true") return true;
      if (s == "false") return false;
    }
    fail(n, key, "must be true or false");
  }
  std::vector<double> numbers(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence()) fail(n, key, "must be a list of numbers");
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) v.push_back(number(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }
  void known(const YAML::Node& map, const std::string& key, const std::set<std::string>& keys) const {
    if (!map.IsMap()) fail(map, key, "must be a mapping");
    for (const auto& kv : map) {
      const std::string k = kv.first.Scalar();
      if (!keys.count(k)) {
        std::string list;
        for (const auto& x : keys) list += (list.empty() ? "" : ", ") + x;
        fail(kv.first, key.empty() ? k : key + "." + k, "unknown key (known: " + list + ")");
      }
    }
  }

 private:
  std::string source_;
};

Distribution read_distribution(const Reader& rd, const YAML::Node& d, const std::string& where,
                               const std::string& kind) {
  const std::string key = where + "." + kind;
  try {
    if (kind == "uniform") {
      rd.known(d, key, {"low", "high"});
      return uniform(rd.number(d["low"], key + ".low"), rd.number(d["high"], key + ".high"));
    }
    if (kind == "normal") {
      rd.known(d, key, {"mean", "std"});
      return normal(rd.number(d["mean"], key + ".mean"), rd.number(d["std"], key + ".std"));
    }
    if (kind == "truncated_normal") {
      rd.known(d, key, {"mean", "std", "low", "high"});
      return truncated_normal(rd.number(d["mean"], key + ".mean"), rd.number(d["std"], key + ".std"),
                              rd.number(d["low"], key + ".low"), rd.number(d["high"], key + ".high"));
    }
    if (kind == "log_normal") {
      rd.known(d, key, {"mu", "sigma"});
      return log_normal(rd.number(d["mu"], key + ".mu"), rd.number(d["sigma"], key + ".sigma"));
    }
    if (kind == "choice") {
      rd.known(d, key, {"values", "weights"});
      return choice(rd.numbers(d["values"], key + ".values"),
                    d["weights"] ? rd.numbers(d["weights"], key + ".weights") : std::vector<double>{});
    }
    if (kind == "correlated_normal") {
      rd.known(d, key, {"mean", "covariance", "std", "correlation"});
      const std::vector<double> mean = rd.numbers(d["mean"], key + ".mean");
      const auto n = static_cast<Eigen::Index>(mean.size());
      Eigen::MatrixXd cov(n, n);
      auto matrix = [&](const YAML::Node& m, const std::string& k) {
        if (!m.IsSequence() || static_cast<Eigen::Index>(m.size()) != n)
          rd.fail(m, k, "must be a list of " + std::to_string(n) + " rows (one per entry of mean)");
        Eigen::MatrixXd out(n, n);
        for (Eigen::Index i = 0; i < n; ++i) {
          const auto row = rd.numbers(m[static_cast<std::size_t>(i)], k + "[" + std::to_string(i) + "]");
          if (static_cast<Eigen::Index>(row.size()) != n)
            rd.fail(m[static_cast<std::size_t>(i)], k + "[" + std::to_string(i) + "]",
                    "must have " + std::to_string(n) + " entries");
          for (Eigen::Index j = 0; j < n; ++j) out(i, j) = row[static_cast<std::size_t>(j)];
        }
        return out;
      };
      if (d["covariance"]) {
        if (d["std"] || d["correlation"]) rd.fail(d, key, "give covariance, or std and correlation, not both");
        cov = matrix(d["covariance"], key + ".covariance");
      } else {
        const std::vector<double> sd = rd.numbers(d["std"], key + ".std");
        if (static_cast<Eigen::Index>(sd.size()) != n) rd.fail(d["std"], key + ".std", "must have one entry per entry of mean");
        for (double s : sd)
          if (!(s > 0.0)) rd.fail(d["std"], key + ".std", "every entry must be > 0");
        const Eigen::MatrixXd corr = d["correlation"] ? matrix(d["correlation"], key + ".correlation")
                                                      : Eigen::MatrixXd::Identity(n, n);
        for (Eigen::Index i = 0; i < n; ++i)
          for (Eigen::Index j = 0; j < n; ++j)
            cov(i, j) = corr(i, j) * sd[static_cast<std::size_t>(i)] * sd[static_cast<std::size_t>(j)];
      }
      return correlated_normal(Eigen::Map<const Eigen::VectorXd>(mean.data(), n), cov);
    }
  } catch (const std::invalid_argument& e) {
    rd.fail(d, key, e.what());
  }
  rd.fail(d, where, "unknown distribution '" + kind + "'");
}

const std::set<std::string> kDistributions = {"uniform", "normal", "truncated_normal", "log_normal",
                                              "choice", "correlated_normal"};

// Deep merge of `over` into `base`; a key written in degrees replaces its twin in radians (and
// the other way round), as the scenario parser refuses both.
void merge(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string k = kv.first.Scalar();
    double f = 1.0;
    const std::string twin = twin_key(k, &f);
    if (!twin.empty() && base[twin].IsDefined()) base.remove(twin);
    if (kv.second.IsMap() && base[k].IsDefined() && base[k].IsMap()) {
      YAML::Node sub = base[k];
      merge(sub, kv.second);
    } else {
      base[k] = YAML::Clone(kv.second);
    }
  }
}

}  // namespace

CampaignError::CampaignError(const std::string& source, int line, const std::string& key,
                             const std::string& reason)
    : std::runtime_error(format_error(source, line, key, reason)) {}

const char* outcome_name(Outcome o) { return kOutcomeNames[static_cast<std::size_t>(o)]; }

std::optional<Outcome> outcome_by_name(const std::string& name) {
  for (int i = 0; i < kOutcomeCount; ++i)
    if (name == kOutcomeNames[static_cast<std::size_t>(i)]) return static_cast<Outcome>(i);
  return std::nullopt;
}

std::vector<PathSegment> parse_key_path(const std::string& path) {
  std::vector<PathSegment> segs;
  std::size_t i = 0;
  const auto bad = [&](const std::string& why) {
    throw std::invalid_argument("malformed key path '" + path + "': " + why);
  };
  if (path.empty()) bad("empty");
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) bad("'[' without ']'");
      int idx = -1;
      const auto r = std::from_chars(path.data() + i + 1, path.data() + close, idx);
      if (r.ec != std::errc() || r.ptr != path.data() + close || idx < 0) bad("index must be an integer >= 0");
      segs.push_back({"", idx});
      i = close + 1;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) bad("ends in '.'");
      }
    } else {
      std::size_t j = i;
      while (j < path.size() && path[j] != '.' && path[j] != '[') ++j;
      if (j == i) bad("empty key");
      segs.push_back({path.substr(i, j - i), -1});
      i = j;
      if (i < path.size() && path[i] == '.') {
        ++i;
        if (i == path.size()) bad("ends in '.'");
      }
    }
  }
  if (segs.front().key.empty()) bad("starts with an index");
  return segs;
}

Design Campaign::design() const {
  std::vector<int> levels;
  if (sampling == SamplingMethod::Grid)
    for (const auto& d : dispersions)
      for (int k = 0; k < d.dimensions(); ++k) {
        int l = d.levels > 0 ? d.levels : grid_levels;
        if (d.levels == 0 && d.distribution.kind == DistKind::Choice)
          l = static_cast<int>(d.distribution.values.size());
        levels.push_back(l);
      }
  if (sampling == SamplingMethod::Saltelli)
    return Design(sampling, seed, base_samples, dimensions, {}, factor_of_dimension);
  return Design(sampling, seed, runs, dimensions, levels);
}

RunInput run_input(const Campaign& c, const Design& design, std::uint64_t index) {
  RunInput in;
  in.index = index;
  in.seed = run_seed(c.seed, index);
  std::vector<double> u(static_cast<std::size_t>(c.dimensions));
  design.point(index, u.data());
  for (const auto& d : c.dispersions) {
    const int n = static_cast<int>(d.paths.size());
    std::vector<double> x(static_cast<std::size_t>(n));
    if (d.distribution.kind == DistKind::CorrelatedNormal)
      d.distribution.sample(&u[static_cast<std::size_t>(d.first_dimension)], x.data());
    else
      for (int k = 0; k < n; ++k)
        d.distribution.sample(&u[static_cast<std::size_t>(d.first_dimension + k)], &x[static_cast<std::size_t>(k)]);
    for (int k = 0; k < n; ++k) {
      double v = x[static_cast<std::size_t>(k)];
      const double nominal = d.nominal[static_cast<std::size_t>(k)];
      if (d.apply == Apply::Add) v = nominal + v;
      if (d.apply == Apply::Scale) v = nominal * v;
      if (d.integer) v = std::nearbyint(v);
      in.values.push_back(v);
    }
  }
  return in;
}

std::string run_scenario_yaml(const Campaign& c, const RunInput& in) {
  YAML::Node tree = YAML::Load(c.base_yaml);
  std::size_t k = 0;
  for (const auto& d : c.dispersions)
    for (const auto& p : d.paths) set_at(tree, parse_key_path(p), YAML::Node(num(in.values[k++])));
  tree["seed"] = std::to_string(in.seed);
  YAML::Emitter em;
  em.SetDoublePrecision(17);
  em << tree;
  return std::string("# ") + c.name + ", run " + std::to_string(in.index) + "\n" + em.c_str() + "\n";
}

Scenario run_scenario(const Campaign& c, const RunInput& in) {
  return io::load_scenario_string(run_scenario_yaml(c, in), c.base_source);
}

Campaign load_campaign_string(const std::string& text, const std::string& source_name) {
  Campaign c;
  c.source = source_name;
  c.text = text;
  const Reader rd(source_name);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw CampaignError(source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax error: " + e.msg);
  }
  if (!root.IsMap()) rd.fail(root, "", "a campaign file is a mapping (name, base, seed, runs, dispersions, ...)");
  rd.known(root, "", {"name", "description", "base", "seed", "runs", "sampling", "grid_levels", "base_samples",
                      "time_limit_s", "overrides", "dispersions", "convergence", "criteria", "logs",
                      "trajectory_outcomes"});
  if (root["trajectory_outcomes"]) c.trajectory_outcomes = rd.boolean(root["trajectory_outcomes"], "trajectory_outcomes");
  c.name = root["name"] ? rd.string(root["name"], "name")
                        : std::filesystem::path(source_name).stem().string();
  if (root["description"]) c.description = rd.string(root["description"], "description");
  c.seed = root["seed"] ? rd.integer(root["seed"], "seed", 0) : 1;

  // The base scenario: a file relative to the campaign's folder, or the embedded paper one.
  YAML::Node tree(YAML::NodeType::Map);
  c.base = root["base"] ? rd.string(root["base"], "base") : "paper";
  if (c.base == "paper") {
    c.base_source = source_name;
  } else {
    std::filesystem::path p(c.base);
    if (p.is_relative()) p = std::filesystem::path(source_name).parent_path() / p;
    c.base_source = p.string();
    std::ifstream f(p);
    if (!f) rd.fail(root["base"], "base", "cannot open the scenario file '" + p.string() + "'");
    std::stringstream ss;
    ss << f.rdbuf();
    try {
      io::load_scenario_string(ss.str(), c.base_source);  // its own errors, with its own lines
      tree = YAML::Load(ss.str());
    } catch (const io::ScenarioError& e) {
      rd.fail(root["base"], "base", std::string("the base scenario does not load: ") + e.what());
    }
    if (!tree.IsMap()) tree = YAML::Node(YAML::NodeType::Map);
  }
  int overrides_line = 0;
  if (root["overrides"]) {
    if (!root["overrides"].IsMap()) rd.fail(root["overrides"], "overrides", "must be a mapping of scenario keys");
    merge(tree, root["overrides"]);
    overrides_line = Reader::line(root["overrides"]);
  }
  Scenario nominal0;
  try {
    YAML::Emitter em;
    em << tree;
    nominal0 = io::load_scenario_string(em.c_str(), c.base_source);
  } catch (const io::ScenarioError& e) {
    rd.fail(overrides_line, "overrides" + (e.key().empty() ? std::string() : "." + e.key()), e.reason());
  }
  // Every key's value as the parser saw it (radians, matrices): where nominal values and whole
  // vectors come from when the base file does not give them.
  const YAML::Node canonical = YAML::Load(io::scenario_to_yaml(nominal0));

  const std::string method = root["sampling"] ? rd.string(root["sampling"], "sampling") : "random";
  if (method == "random") c.sampling = SamplingMethod::Random;
  else if (method == "latin_hypercube") c.sampling = SamplingMethod::LatinHypercube;
  else if (method == "sobol") c.sampling = SamplingMethod::Sobol;
  else if (method == "grid") c.sampling = SamplingMethod::Grid;
  else if (method == "saltelli") c.sampling = SamplingMethod::Saltelli;
  else rd.fail(root["sampling"], "sampling", "must be random, latin_hypercube, sobol, grid or saltelli, got '" + method + "'");
  if (root["base_samples"] && c.sampling != SamplingMethod::Saltelli)
    rd.fail(root["base_samples"], "base_samples", "only for sampling: saltelli");
  if (root["grid_levels"] && c.sampling != SamplingMethod::Grid)
    rd.fail(root["grid_levels"], "grid_levels", "only for sampling: grid");
  if (root["grid_levels"]) c.grid_levels = static_cast<int>(rd.integer(root["grid_levels"], "grid_levels", 1));
  if (c.sampling == SamplingMethod::Grid) {
    if (root["runs"]) rd.fail(root["runs"], "runs", "a grid's run count is the product of its levels: leave runs out");
  } else if (c.sampling == SamplingMethod::Saltelli) {
    if (root["runs"])
      rd.fail(root["runs"], "runs", "Saltelli's design makes N (factors + 2) runs from base_samples: N; leave runs out");
    if (!root["base_samples"]) rd.fail(root, "base_samples", "required for sampling: saltelli (the number N of base samples)");
    c.base_samples = rd.integer(root["base_samples"], "base_samples", 2);
  } else {
    if (!root["runs"]) rd.fail(root, "runs", "required (the number of runs)");
    c.runs = rd.integer(root["runs"], "runs", 1);
  }
  if (root["time_limit_s"]) {
    c.time_limit_s = rd.number(root["time_limit_s"], "time_limit_s");
    if (!(c.time_limit_s > 0.0)) rd.fail(root["time_limit_s"], "time_limit_s", "must be > 0");
  }

  // Dispersions.
  const YAML::Node ds = root["dispersions"];
  if (ds && !ds.IsSequence()) rd.fail(ds, "dispersions", "must be a list");
  std::set<std::string> seen;
  for (std::size_t i = 0; ds && i < ds.size(); ++i) {
    const YAML::Node n = ds[i];
    const std::string where = "dispersions[" + std::to_string(i) + "]";
    if (!n.IsMap()) rd.fail(n, where, "must be a mapping with key (or keys) and one distribution");
    std::set<std::string> allowed = {"key", "keys", "apply", "integer", "levels"};
    allowed.insert(kDistributions.begin(), kDistributions.end());
    rd.known(n, where, allowed);
    Dispersion d;
    d.line = Reader::line(n);
    std::string kind;
    for (const auto& k : kDistributions)
      if (n[k]) {
        if (!kind.empty()) rd.fail(n, where, "one distribution per dispersion, got " + kind + " and " + k);
        kind = k;
      }
    if (kind.empty()) rd.fail(n, where, "needs a distribution (uniform, normal, truncated_normal, log_normal, choice or correlated_normal)");
    d.distribution = read_distribution(rd, n[kind], where, kind);
    if (n["apply"]) {
      const std::string a = rd.string(n["apply"], where + ".apply");
      if (a == "set") d.apply = Apply::Set;
      else if (a == "add") d.apply = Apply::Add;
      else if (a == "scale") d.apply = Apply::Scale;
      else rd.fail(n["apply"], where + ".apply", "must be set, add or scale, got '" + a + "'");
    }
    if (n["integer"]) d.integer = rd.boolean(n["integer"], where + ".integer");
    if (n["levels"]) {
      if (c.sampling != SamplingMethod::Grid) rd.fail(n["levels"], where + ".levels", "only for sampling: grid");
      d.levels = static_cast<int>(rd.integer(n["levels"], where + ".levels", 1));
    }
    std::vector<std::pair<std::string, YAML::Node>> keys;
    if (n["key"] && n["keys"]) rd.fail(n, where, "give key or keys, not both");
    if (n["key"]) keys.emplace_back(rd.string(n["key"], where + ".key"), n["key"]);
    else if (n["keys"] && n["keys"].IsSequence())
      for (const auto& k : n["keys"]) keys.emplace_back(rd.string(k, where + ".keys"), k);
    else rd.fail(n, where, "needs key: PATH (or keys: [PATH, ...])");
    // Several keys under one scalar distribution are drawn independently, each its own dimension.
    for (const auto& [key, knode] : keys) {
      d.key += (d.key.empty() ? "" : ", ") + key;
      std::vector<PathSegment> segs;
      try {
        segs = parse_key_path(key);
      } catch (const std::invalid_argument& e) {
        rd.fail(knode, key, e.what());
      }
      if (segs.front().key == "seed") rd.fail(knode, key, "the seed is the campaign's (each run's derives from it)");
      // The key (a scalar, vector or matrix) the path points into.
      std::vector<PathSegment> vec = segs;
      bool indexed = false;
      while (!vec.empty() && vec.back().key.empty()) {
        vec.pop_back();
        indexed = true;
      }
      auto node = lookup(tree, vec);
      if (!node) {
        // Not in the base file: from its twin in the other angle unit, or from the parsed default.
        double f = 1.0;
        const std::string twin = twin_key(vec.back().key, &f);
        std::vector<PathSegment> tvec = vec;
        if (!twin.empty()) tvec.back().key = twin;
        if (auto t = !twin.empty() ? lookup(tree, tvec) : std::nullopt) {
          set_at(tree, vec, scaled_copy(*t, f));
          erase_at(tree, tvec);
        } else if (auto cn = lookup(canonical, vec)) {
          set_at(tree, vec, YAML::Clone(*cn));
        } else if (auto ct = !twin.empty() ? lookup(canonical, tvec) : std::nullopt) {
          set_at(tree, vec, scaled_copy(*ct, f));
        }
        node = lookup(tree, vec);
      }
      if (indexed) {
        if (!node || !node->IsSequence())
          rd.fail(knode, key, "names an entry of '" + path_text(vec) +
                                  "', which is not a list in the base scenario (nor in its defaults)");
        const auto leaf = lookup(tree, segs);
        if (!leaf) rd.fail(knode, key, "index beyond the entries of '" + path_text(vec) + "' (" +
                                           std::to_string(node->size()) + " entries)");
        if (!leaf->IsScalar()) rd.fail(knode, key, "names a list, not a number: give its entries");
        d.paths.push_back(path_text(segs));
      } else if (node && node->IsSequence()) {
        for (std::size_t e = 0; e < node->size(); ++e) {
          if (!(*node)[e].IsScalar())
            rd.fail(knode, key, "names a matrix: disperse its entries, e.g. " + key + "[0][0]");
          d.paths.push_back(path_text(vec) + "[" + std::to_string(e) + "]");
        }
      } else {
        d.paths.push_back(path_text(segs));
      }
    }
    for (const auto& p : d.paths) {
      if (!seen.insert(p).second) rd.fail(d.line, p, "dispersed twice");
      auto v = lookup(tree, parse_key_path(p));
      double nominal = kNaN;
      if (v && v->IsScalar()) {
        try {
          nominal = v->as<double>();
        } catch (const YAML::Exception&) {
          rd.fail(d.line, p, "the base scenario's value '" + v->Scalar() + "' is not a number");
        }
      }
      if (d.apply != Apply::Set && !std::isfinite(nominal))
        rd.fail(d.line, p, std::string("apply: ") + (d.apply == Apply::Add ? "add" : "scale") +
                               " needs a nominal value, and the base scenario has none at this key");
      d.nominal.push_back(nominal);
    }
    if (d.distribution.kind == DistKind::CorrelatedNormal &&
        d.distribution.dimensions() != static_cast<int>(d.paths.size()))
      rd.fail(d.line, d.key, "correlated_normal has " + std::to_string(d.distribution.dimensions()) +
                                 " entries in mean, the keys name " + std::to_string(d.paths.size()) + " values");
    d.first_dimension = c.dimensions;
    c.dimensions += d.dimensions();
    if (d.distribution.kind == DistKind::CorrelatedNormal) {
      std::string group;  // no commas: the HDF5 attributes list names comma-separated
      for (const auto& p : d.paths) group += (group.empty() ? "" : "+") + p;
      c.factor_names.push_back(group);
      c.factor_of_dimension.insert(c.factor_of_dimension.end(), static_cast<std::size_t>(d.dimensions()),
                                   static_cast<int>(c.factor_names.size()) - 1);
    } else {
      for (const auto& p : d.paths) {
        c.factor_names.push_back(p);
        c.factor_of_dimension.push_back(static_cast<int>(c.factor_names.size()) - 1);
      }
    }
    for (const auto& p : d.paths) c.input_columns.push_back(p);
    c.dispersions.push_back(std::move(d));
  }
  {
    YAML::Emitter em;
    em.SetDoublePrecision(17);
    em << tree;
    c.base_yaml = em.c_str();
  }
  try {
    c.nominal = io::load_scenario_string(c.base_yaml, c.base_source);
  } catch (const io::ScenarioError& e) {
    rd.fail(0, e.key(), e.reason());
  }

  // Convergence thresholds (time_to_converge_s) and criteria.
  if (const YAML::Node cv = root["convergence"]) {
    rd.known(cv, "convergence", {"position_m", "orientation_deg", "orientation_rad"});
    if (cv["position_m"]) c.converged_position_m = rd.number(cv["position_m"], "convergence.position_m");
    if (cv["orientation_deg"] && cv["orientation_rad"]) rd.fail(cv, "convergence", "orientation_deg or orientation_rad, not both");
    if (cv["orientation_deg"]) c.converged_orientation_rad = rd.number(cv["orientation_deg"], "convergence.orientation_deg") * kDeg;
    if (cv["orientation_rad"]) c.converged_orientation_rad = rd.number(cv["orientation_rad"], "convergence.orientation_rad");
    if (!(c.converged_position_m > 0.0) || !(c.converged_orientation_rad > 0.0))
      rd.fail(cv, "convergence", "thresholds must be > 0");
  }
  Criterion status;
  status.column = "ok_status";
  status.on_status = true;
  status.status = "completed";
  status.text = "status == completed";
  c.criteria.push_back(status);
  if (const YAML::Node cr = root["criteria"]) {
    if (!cr.IsSequence()) rd.fail(cr, "criteria", "must be a list of {outcome, min, max}");
    std::set<std::string> columns = {"ok_status"};
    for (std::size_t i = 0; i < cr.size(); ++i) {
      const YAML::Node n = cr[i];
      const std::string where = "criteria[" + std::to_string(i) + "]";
      rd.known(n, where, {"outcome", "min", "max"});
      Criterion k;
      k.line = Reader::line(n);
      const std::string name = rd.string(n["outcome"], where + ".outcome");
      const auto o = outcome_by_name(name);
      if (!o) {
        std::string list;
        for (const char* x : kOutcomeNames) list += (list.empty() ? "" : ", ") + std::string(x);
        rd.fail(n["outcome"], where + ".outcome", "unknown outcome '" + name + "' (known: " + list + ")");
      }
      k.outcome = *o;
      if (!c.trajectory_outcomes && (k.outcome == Outcome::TimeToConverge || k.outcome == Outcome::MaxPositionError))
        rd.fail(n["outcome"], where + ".outcome",
                "'" + name + "' needs every cycle's error: not with trajectory_outcomes: false");
      if (n["min"]) k.min = rd.number(n["min"], where + ".min");
      if (n["max"]) k.max = rd.number(n["max"], where + ".max");
      if (!k.min && !k.max) rd.fail(n, where, "needs min or max (or both)");
      if (k.min && k.max && !(*k.min <= *k.max)) rd.fail(n, where, "min must be <= max");
      k.column = "ok_" + name;
      for (int s = 2; columns.count(k.column); ++s) k.column = "ok_" + name + "_" + std::to_string(s);
      columns.insert(k.column);
      k.text = (k.min ? num(*k.min) + " <= " : std::string()) + name + (k.max ? " <= " + num(*k.max) : std::string());
      c.criteria.push_back(k);
    }
  }
  if (const YAML::Node lg = root["logs"]) {
    rd.known(lg, "logs", {"first", "failures"});
    if (lg["first"]) c.keep_first = static_cast<int>(rd.integer(lg["first"], "logs.first", 0));
    if (lg["failures"]) c.keep_failures = rd.boolean(lg["failures"], "logs.failures");
  }

  // The design, and a dry run of the scenario at the design's centre: a dispersed key the
  // scenario does not know, or a value it refuses everywhere, fails here, before any run.
  Design design = [&] {
    try {
      return c.design();
    } catch (const std::invalid_argument& e) {
      rd.fail(root["sampling"], "sampling", e.what());
    }
  }();
  c.runs = design.runs();
  RunInput centre;
  {
    std::vector<double> u(static_cast<std::size_t>(c.dimensions), 0.5);
    for (const auto& d : c.dispersions) {
      std::vector<double> x(d.paths.size());
      if (d.distribution.kind == DistKind::CorrelatedNormal)
        d.distribution.sample(u.data(), x.data());
      else
        for (auto& xi : x) d.distribution.sample(u.data(), &xi);
      for (std::size_t k = 0; k < x.size(); ++k) {
        double v = x[k];
        if (d.apply == Apply::Add) v += d.nominal[k];
        if (d.apply == Apply::Scale) v *= d.nominal[k];
        if (d.integer) v = std::nearbyint(v);
        centre.values.push_back(v);
      }
    }
  }
  centre.seed = c.seed;
  try {
    run_scenario(c, centre);
  } catch (const io::ScenarioError& e) {
    std::size_t flat = 0;
    for (const auto& d : c.dispersions)
      for (std::size_t k = 0; k < d.paths.size(); ++k, ++flat) {
        const std::string& p = d.paths[k];
        const std::string vec = p.substr(0, p.find('['));
        if (e.key() == p || e.key().rfind(p + ".", 0) == 0 || e.key() == vec)
          rd.fail(d.line, e.key(), "at the distribution's centre (" + num(centre.values[flat]) +
                                       ") the scenario says: " + e.reason());
      }
    rd.fail(0, e.key(), "the scenario with the dispersions applied does not load: " + e.reason());
  }
  return c;
}

Campaign load_campaign_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw CampaignError(path, 0, "", "cannot open the campaign file");
  std::stringstream ss;
  ss << f.rdbuf();
  return load_campaign_string(ss.str(), path);
}

}  // namespace spacehil::campaign
