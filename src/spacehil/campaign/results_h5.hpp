#pragma once
// DIR/campaign.h5: the results table in HDF5 (h5py, MATLAB's h5read, the report), written
// from DIR/results.csv and DIR/timing.csv after every campaign, resume and merge.
//
// Layout (HDF5 1.10 format, one 1-D dataset of one row per run each, sorted by run index):
//   /index, /seed (uint64), /status, /reason (variable-length UTF-8 strings),
//   /pass (uint8, 1: every criterion held), /wall_time_s (float64)
//   /inputs/<key path>       float64, one per dispersed value, e.g. /inputs/initial.theta_deg[1]
//   /outcomes/<outcome>      float64 (NaN where a run has none, inf: never converged)
//   /criteria/ok_<...>       uint8, one per criterion (ok_status first)
//   /statistics              attributes passed, runs, pass_probability, pass_ci_low/high (95 %
//                            Wilson); datasets spearman and first_order [outcomes + pass x
//                            inputs] with attributes rows and columns (comma-separated names),
//                            p05, p50, p95, max [outcomes] (completed runs)
//   root attributes: format="spacehil-campaign", format_version, campaign_name, campaign_file,
//   campaign_yaml, base, base_scenario_yaml, seed, sampling, runs (planned), rows (in the
//   table), time_limit_s, criteria ("; "-joined), input_columns, outcome_columns,
//   criterion_columns (comma-separated), spacehil_version, hdf5_version, created_utc.
// Every dataset has a `description` attribute; inputs carry the dispersion they come from.
#include <stdexcept>
#include <string>

#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/campaign/statistics.hpp"

namespace spacehil::campaign {

inline constexpr int kCampaignH5FormatVersion = 1;

// Writes `path` (atomically: path.tmp, then rename). Throws ResultsStoreError.
void write_campaign_h5(const Campaign& c, const ResultsTable& table, const std::string& timing_csv,
                       const CampaignStatistics& stats, const std::string& path);

// True when `path` is an HDF5 file whose root attribute format is "spacehil-campaign".
bool is_campaign_h5(const std::string& path);

}  // namespace spacehil::campaign
