"""spacehil from Python: the C++ core of the HIL validation of space-manipulator control.

The same library as the ``spacehil`` command, not a second implementation:

- ``Model``: the satellite-manipulator system and its quantities (paper eqs. 1-12) with the names
  and units of ``spacehil model``'s JSON (``Model.report()`` returns that JSON as a dict).
- ``Scenario``, ``ModelPlant``, ``Controller``, ``testbed()``: the loop's parts, for a loop or a
  control law written in Python; ``run()`` for the whole experiment (``spacehil run``).
- ``read_log()``, ``validate()``, ``read_campaign_results()``: run logs, post-test validation,
  campaign tables.

SI units and radians throughout (degrees only in names ending in ``_deg``). Frames are in the
names: ``_ine`` the inertial frame, ``_base`` the arm base frame, ``_ee`` the end effector;
``R_a_b`` maps b coordinates to a (docs/conventions.md). Errors of the C++ side arrive as the
exceptions below with the C++ messages (a scenario's: ``file:line: key: reason``).
"""
import json as _json
import os as _os

import numpy as _np

from . import _spacehil
from ._spacehil import (CampaignError, Controller, ExperimentSetupError, Model, ModelError,
                        ModelPlant, ModelReportError, ResultsStoreError, Robot, RunLogError,
                        Scenario, ScenarioError, robot_names, testbed)

__all__ = [
    "Model", "Scenario", "ModelPlant", "Controller", "Robot", "testbed", "run", "load_scenario",
    "read_log", "RunLog", "validate", "read_campaign_results", "robot_names", "model",
    "ScenarioError", "ModelError", "ModelReportError", "RunLogError", "ExperimentSetupError",
    "ResultsStoreError", "CampaignError",
]


def _report(self, theta_m=None, dtheta_m=None, r_s_ine=None, Theta_s_ine=None, v_s_omega_s=None):
    """Every key of ``spacehil model``'s JSON at this state, as a dict (matrices as lists of rows).

    Without arguments the model's default state (``theta_default`` etc.); theta_m [rad],
    dtheta_m [rad/s], r_s_ine [m], Theta_s_ine (ZYX, rad), v_s_omega_s (6,) (default: eq. 7).
    Joints outside their limits raise ModelReportError, as the CLI refuses them.
    """
    return _json.loads(self._report_json(theta_m, dtheta_m, r_s_ine, Theta_s_ine, v_s_omega_s))


Model.report = _report


def load_scenario(scenario):
    """A Scenario from a Scenario, a file path, or YAML text (a string with a newline or ':'
    that names no file). Raises ScenarioError ("file:line: key: reason")."""
    if isinstance(scenario, Scenario):
        return scenario
    if scenario is None:
        return Scenario.paper()
    text = _os.fspath(scenario)
    if _os.path.exists(text) or ("\n" not in text and ":" not in text):
        return Scenario.load(text)
    return Scenario.from_yaml(text)


def model(robot="iiwa14", scenario=None):
    """A Model: a built-in robot on the paper's satellite, or the system of a scenario (path,
    YAML text or Scenario: URDF chains and trees, DH tables, built-in robots)."""
    if scenario is not None:
        return Model.from_scenario(load_scenario(scenario))
    return Model.builtin(robot)


def run(scenario=None, out=None, seed=None, duration=None, realtime=False, write_log=True,
        warn=None):
    """Runs the experiment as ``spacehil run [SCENARIO] --out OUT`` does, the GIL released.

    scenario: a path, YAML text or Scenario (default: the paper's, embedded). out: the output
    directory (default: the scenario's output.directory); the log is OUT/<name>.h5, the same HDF5
    file the CLI writes. Returns the summary as a dict (status, final errors [m, rad], drift [m,
    rad], loop timing [s], log_path, ...); a run that fails has status != 'completed' (the CLI's
    exit code 3 or 4). Ctrl-C stops the run safely (the log is closed) and raises
    KeyboardInterrupt. Setup errors raise ExperimentSetupError, bad scenarios ScenarioError.
    """
    sc = load_scenario(scenario)
    return _spacehil._run(sc, "" if out is None else _os.fspath(out), seed, duration, realtime,
                          write_log, warn)


class RunLog(dict):
    """A run log: dataset name -> numpy array ([records] or [records, columns]).

    ``units[name]`` is each dataset's unit, ``summary`` the run's summary attributes,
    ``attrs`` every root attribute (numbers and strings), ``scenario`` the scenario it ran
    (a Scenario, from the log's own copy), ``complete``/``truncated``/``warnings`` as
    ``spacehil export`` reports them. float32 datasets (``single_precision``) are returned as
    float64 holding exactly the stored floats.
    """

    def __init__(self, raw):
        super().__init__(raw.pop("data"))
        self.path = raw["path"]
        self.units = raw["units"]
        self.summary = raw["summary"]
        self.attrs = dict(raw["numbers"])
        self.attrs.update(raw["strings"])
        self.complete = raw["complete"]
        self.truncated = raw["truncated"]
        self.records = raw["records"]
        self.n_joints = raw["n_joints"]
        self.scenario_name = raw["scenario_name"]
        self.scenario_yaml = raw["scenario_yaml"]
        self.single_precision = set(raw["single_precision"])
        self.warnings = raw["warnings"]

    @property
    def scenario(self):
        return Scenario.from_yaml(self.scenario_yaml, self.path)

    def __repr__(self):
        return "RunLog(%r, %d records, %d datasets)" % (self.path, self.records, len(self))


def read_log(path):
    """Reads a run log (HDF5, ``spacehil run``) into a RunLog. Raises RunLogError naming the
    file (and the dataset) when it is no run log."""
    return RunLog(_spacehil._read_log(_os.fspath(path)))


def validate(log_path, out=None, step=0.005, friction=True, polynomial_simulation=True,
             noise_sigma_deg=None, cutoff_hz=None):
    """``spacehil validate LOG``: writes LOG.validation.h5 (or OUT) and returns its tables.

    Returns {'path', 'summary' (dict, docs/validation_h5.md), 'table' (the text the CLI prints),
    'notes', 't' (records,) [s], 'poly_error', 'spline_error' (records, n) [rad]}; an emulation
    run also 'emulation_reference': the log against the pure simulation in microgravity, the
    arrays of /emulation_reference in the file (docs/emulation.md).
    """
    r = _spacehil._validate(_os.fspath(log_path), "" if out is None else _os.fspath(out), step,
                            friction, polynomial_simulation, noise_sigma_deg, cutoff_hz)
    r["summary"] = _json.loads(r.pop("summary_json"))
    r.pop("torque_analysis_note", None)
    return r


def _column(values):
    try:
        return _np.array([float(v) if v != "" else _np.nan for v in values], dtype=float)
    except ValueError:
        return _np.array(values, dtype=object)


def read_campaign_results(path):
    """A campaign's results table (DIR/results.csv, or DIR) as column name -> numpy array
    (numbers as float64, empty cells NaN, other columns as str objects), rows by run index."""
    path = _os.fspath(path)
    if _os.path.isdir(path):
        path = _os.path.join(path, "results.csv")
    columns, rows = _spacehil._read_results(path)
    return {name: _column([r[i] for r in rows]) for i, name in enumerate(columns)}
