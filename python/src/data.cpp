// Run logs, validation and campaign results for Python, through the readers the CLI uses.
#include "bindings.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/validation/validate_run.hpp"

namespace spacehil::python {

void bind_data(py::module_& m) {
  m.def(
      "_read_log",
      [](const std::string& path) {
        io::RunLog log = io::read_run_log(path);
        py::dict d, data;
        d["path"] = log.path;
        d["complete"] = log.complete;
        d["truncated"] = log.truncated;
        d["records"] = log.records;
        d["n_joints"] = log.n_joints;
        d["scenario_name"] = log.scenario_name;
        d["scenario_yaml"] = log.scenario_yaml;
        d["strings"] = log.strings;
        d["numbers"] = log.numbers;
        d["summary"] = log.summary;
        d["units"] = log.units;
        d["warnings"] = log.warnings;
        std::vector<std::string> single(log.single_precision.begin(), log.single_precision.end());
        d["single_precision"] = single;
        for (auto& [name, v] : log.scalars) data[py::str(name)] = to_numpy(std::move(v));
        for (auto& [name, a] : log.arrays) data[py::str(name)] = to_numpy(std::move(a));
        d["data"] = data;
        return d;
      },
      py::arg("path"));

  m.def(
      "_validate",
      [](const std::string& log_path, const std::string& out, double step, bool friction,
         bool polynomial_simulation, std::optional<double> noise_sigma_deg, std::optional<double> cutoff_hz) {
        validation::ValidationOptions vo;
        if (!(step > 0.0)) throw py::value_error("step: must be a positive number of seconds");
        vo.step = step;
        vo.friction = friction;
        vo.polynomial_simulation = polynomial_simulation;
        if (noise_sigma_deg) vo.noise_sigma = *noise_sigma_deg * 3.14159265358979323846 / 180.0;
        if (cutoff_hz) vo.spline_cutoff_hz = *cutoff_hz;
        std::string path;
        validation::ValidationResult r;
        {
          py::gil_scoped_release release;
          const io::RunLog log = io::read_run_log(log_path);
          r = validation::validate_run(log, vo);
          path = out.empty() ? validation::validation_path_for(log_path) : out;
          validation::write_validation_file(r, path);
        }
        py::dict d;
        d["path"] = path;
        d["summary_json"] = r.summary_json;
        d["table"] = validation::summary_table(r);
        d["notes"] = r.notes;
        d["t"] = to_numpy(std::move(r.t_log));
        d["poly_error"] = to_numpy(std::move(r.poly_error));
        d["spline_error"] = to_numpy(std::move(r.spline_error));
        if (r.emulation) {
          EmulationComparison& e = *r.emulation;
          py::dict em;
          em["t"] = to_numpy(std::move(e.t));
          em["theta_emulated"] = to_numpy(std::move(e.theta_emulated));
          em["theta_pure"] = to_numpy(std::move(e.theta_pure));
          em["r_ee_emulated_ine"] = to_numpy(std::move(e.r_ee_emulated_ine));
          em["r_ee_pure_ine"] = to_numpy(std::move(e.r_ee_pure_ine));
          em["ee_distance"] = to_numpy(std::move(e.ee_distance));
          em["joint_error"] = to_numpy(std::move(e.joint_error));
          em["satellite_distance"] = to_numpy(std::move(e.satellite_distance));
          em["normal_force_pure"] = to_numpy(std::move(e.normal_force_pure));
          em["penetration_pure"] = to_numpy(std::move(e.penetration_pure));
          em["kinetic_energy_emulated"] = to_numpy(std::move(e.kinetic_energy_emulated));
          em["kinetic_energy_pure"] = to_numpy(std::move(e.kinetic_energy_pure));
          d["emulation_reference"] = em;
        }
        d["torque_analysis_note"] = "the torque tables are in summary['torque'] (docs/validation_h5.md)";
        return d;
      },
      py::arg("log_path"), py::arg("out") = "", py::arg("step") = 0.005, py::arg("friction") = true,
      py::arg("polynomial_simulation") = true, py::arg("noise_sigma_deg") = py::none(),
      py::arg("cutoff_hz") = py::none());

  m.def(
      "_read_results",
      [](const std::string& path) {
        const campaign::ResultsTable t = campaign::read_results(path);
        return py::make_tuple(t.columns, t.rows);
      },
      py::arg("csv_path"));
}

}  // namespace spacehil::python
