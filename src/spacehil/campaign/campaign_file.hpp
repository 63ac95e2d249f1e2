#pragma once
// Campaign files (YAML): a base scenario, dispersions of its keys by key path, the sampling, the
// success criteria and which logs to keep. Format: docs/campaigns.md. Everything is checked
// before any run starts; the first problem throws CampaignError naming the campaign file, the
// line, the key and the reason.
//
// A run's scenario is the base scenario's YAML tree with the run's dispersed values written in
// at their key paths, parsed by the scenario parser (io/scenario_yaml.hpp): every numeric key
// of a scenario is dispersible, and a value the scenario rejects is reported by its key path.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "spacehil/campaign/distributions.hpp"
#include "spacehil/campaign/sampling.hpp"
#include "spacehil/scenario/scenario.hpp"

namespace spacehil::campaign {

// what() = "<source>:<line>: <key>: <reason>" (line when known).
class CampaignError : public std::runtime_error {
 public:
  CampaignError(const std::string& source, int line, const std::string& key, const std::string& reason);
};

enum class Apply { Set, Add, Scale };  // value = x, nominal + x, nominal * x

struct Dispersion {
  std::string key;                 // as written (`key:` or the `keys:` list joined by ", ")
  std::vector<std::string> paths;  // one scalar key path per value, e.g. initial.theta_deg[1]
  // A scalar distribution draws every path independently; correlated_normal draws them jointly.
  Distribution distribution;
  Apply apply = Apply::Set;
  bool integer = false;   // rounded to the nearest integer (after apply)
  int levels = 0;         // grid sampling: points per dimension (0: the campaign's grid_levels)
  std::vector<double> nominal;  // base value at each path (add/scale; NaN where none)
  int first_dimension = 0;      // in the design's point
  int line = 0;
  int dimensions() const {
    return distribution.kind == DistKind::CorrelatedNormal ? distribution.dimensions()
                                                           : static_cast<int>(paths.size());
  }
};

// The run's outcomes, in table order (outcomes.hpp computes them).
enum class Outcome {
  FinalPositionError, FinalOrientationError, TimeToConverge, MaxPositionError, SatelliteDrift,
  SatelliteRotation, VelocityLimitedCycles, JointLimitCycles, LongIterations, DroppedCommands,
  DelayedCommands, Cycles, SimulatedTime,
  // A capture scenario's (NaN in runs without a target): 1/0, s, rad/s, rad, and the peak
  // detumbling joint torque over the limit (docs/capture.md).
  CaptureSuccess, TimeToGrasp, ResidualRate, AttitudeExcursion, DetumbleTorqueRatio,
};
inline constexpr int kOutcomeCount = 18;
const char* outcome_name(Outcome o);  // e.g. final_position_error_m
std::optional<Outcome> outcome_by_name(const std::string& name);

struct Criterion {
  std::string column;  // ok_<outcome>[_k]
  bool on_status = false;  // status must equal `status`
  std::string status;
  Outcome outcome = Outcome::FinalPositionError;
  std::optional<double> min, max;  // inclusive bounds
  int line = 0;
  std::string text;  // e.g. "final_position_error_m <= 0.001"
};

struct Campaign {
  std::string name, description;
  std::string source;      // the campaign file
  std::string text;        // its text (resume checks it is unchanged)
  std::string base;        // "paper" or the base scenario's path as written
  std::string base_source; // the path the scenario parser resolves relative files against
  std::string base_yaml;   // base scenario + overrides, with dispersed vectors made whole
  Scenario nominal;        // base_yaml parsed
  std::uint64_t seed = 1;
  std::uint64_t runs = 0;
  SamplingMethod sampling = SamplingMethod::Random;
  std::uint64_t base_samples = 0;  // saltelli: N (runs = N (factors + 2))
  int grid_levels = 3;
  double time_limit_s = 0.0;  // wall time per run; 0: none
  std::vector<Dispersion> dispersions;
  std::vector<std::string> input_columns;  // every path of every dispersion, in order
  int dimensions = 0;
  // The factors of variance-based indices: each scalar path alone, a correlated_normal
  // dispersion as one (its paths joined by '+'); factor_of_dimension maps the design's dimensions.
  std::vector<std::string> factor_names;
  std::vector<int> factor_of_dimension;
  double converged_position_m = 1e-3, converged_orientation_rad = 1e-3;
  // false: no per-cycle record for the run's outcomes (about 9 % of an ideal run's time):
  // time_to_converge_s and max_position_error_m are then NaN, and no criterion may use them.
  bool trajectory_outcomes = true;
  std::vector<Criterion> criteria;  // the first is always status == completed
  int keep_first = 0;          // full HDF5 logs of runs 0 .. keep_first - 1
  bool keep_failures = true;   // and of every run that fails a criterion

  Design design() const;
};

Campaign load_campaign_file(const std::string& path);
Campaign load_campaign_string(const std::string& text, const std::string& source_name);

// Run `index`'s seed and dispersed values (one per input column).
struct RunInput {
  std::uint64_t index = 0, seed = 0;
  std::vector<double> values;
};
RunInput run_input(const Campaign& c, const Design& design, std::uint64_t index);

// The run's scenario YAML tree as text (values written at their paths, the run's seed), and it
// parsed. run_scenario throws io::ScenarioError when the scenario rejects a dispersed value.
std::string run_scenario_yaml(const Campaign& c, const RunInput& in);
Scenario run_scenario(const Campaign& c, const RunInput& in);

// Key paths: "a.b[2].c" -> segments; throws std::invalid_argument for a malformed path.
struct PathSegment {
  std::string key;   // empty: an index
  int index = -1;
};
std::vector<PathSegment> parse_key_path(const std::string& path);

}  // namespace spacehil::campaign
