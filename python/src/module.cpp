// The _spacehil extension: C++ errors become Python exceptions with the same messages.
#include "bindings.hpp"
#include "spacehil/campaign/campaign_file.hpp"
#include "spacehil/campaign/results_store.hpp"
#include "spacehil/experiment/run_experiment.hpp"
#include "spacehil/io/model_report.hpp"
#include "spacehil/io/run_log_reader.hpp"
#include "spacehil/io/scenario_yaml.hpp"
#include "spacehil/model/error.hpp"

PYBIND11_MODULE(_spacehil, m) {
  namespace py = pybind11;
  using namespace spacehil;
  m.doc() = "spacehil's C++ core (use the `spacehil` package around it)";
  // Bad input is a ValueError, like the CLI's exit code 2; the message is the C++ one.
  auto base = py::register_exception<ModelError>(m, "ModelError", PyExc_ValueError);
  py::register_exception<io::ScenarioError>(m, "ScenarioError", PyExc_ValueError);
  py::register_exception<io::ModelReportError>(m, "ModelReportError", PyExc_ValueError);
  py::register_exception<io::RunLogError>(m, "RunLogError", PyExc_OSError);
  py::register_exception<ExperimentSetupError>(m, "ExperimentSetupError", PyExc_ValueError);
  py::register_exception<campaign::ResultsStoreError>(m, "ResultsStoreError", PyExc_ValueError);
  py::register_exception<campaign::CampaignError>(m, "CampaignError", PyExc_ValueError);
  (void)base;
  spacehil::python::bind_models(m);
  spacehil::python::bind_loop(m);
  spacehil::python::bind_data(m);
}
