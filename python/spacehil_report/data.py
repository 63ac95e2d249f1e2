"""The two inputs of the report, read completely and checked before anything is drawn.

The run log is written by `spacehil run` (src/spacehil/io/log_writer), the validation file by
`spacehil validate` (layout: docs/validation_h5.md). Both are read into memory at once: they
are at most a few tens of MB, and a file that fails halfway must fail before any figure is
written, not leave half a report behind.
"""
import json
from dataclasses import dataclass

import numpy as np

from .errors import ReportError
from .hdf5 import H5Input

# Log datasets the report uses: name -> shape (J = joints, N = logged cycles).
LOG_DATASETS = {
    "t": ("N",),
    "theta_measured": ("N", "J"),
    "tau_measured": ("N", "J"),
    "r_ee_ine": ("N", 3),
    "Theta_ee_ine": ("N", 3),
    "r_ee_desired_ine": ("N", 3),
    "Theta_ee_desired_ine": ("N", 3),
    "r_s_ine": ("N", 3),
    "Theta_s_ine": ("N", 3),
    "period": ("N",),
    "compute_time": ("N",),
}

# Quantities compared by the open-loop free-floating simulation, with their column count and
# SI unit (docs/validation_h5.md, "<q> in /free_floating/{sim,hil,diff}").
FREE_FLOATING_QUANTITIES = {
    "r_ee_ine": (3, "m"),
    "Theta_ee_ine": (3, "rad"),
    "r_s_ine": (3, "m"),
    "Theta_s_ine": (3, "rad"),
    "theta": ("J", "rad"),
}

APPROXIMATIONS = ("polynomial", "spline")

# Log fault bits (log attribute of `faults`): the ones the report names.
FAULT_LONG_ITERATION = 4
FAULT_DEADLINE_MISS = 8


# Every end effector of a system with several (3 columns each, in the order of the log's
# end_effectors attribute); absent from logs of one end effector and from older logs.
END_EFFECTOR_DATASETS = ("r_ees_ine", "Theta_ees_ine", "r_ees_desired_ine",
                         "Theta_ees_desired_ine")


def end_effector_names(attrs):
    """The end effectors a file names in its end_effectors attribute (several, or none)."""
    names = attrs.get("end_effectors", "")
    return [n for n in str(names).split(",") if n] if names else []


@dataclass
class Log:
    path: str
    attrs: dict           # root attributes (scenario_yaml, summary_*, versions, ...)
    data: dict            # LOG_DATASETS plus "faults" (uint32 bits) and "columns" per dataset

    @property
    def n_joints(self):
        return self.data["theta_measured"].shape[1]

    @property
    def end_effectors(self):
        """Names of the end effectors in END_EFFECTOR_DATASETS ([] when not logged)."""
        return end_effector_names(self.attrs) if "r_ees_ine" in self.data else []

    def end_effector(self, name, dataset):
        """N x 3 block of a per-end-effector dataset (r_ees_ine, ...) for one end effector."""
        k = self.end_effectors.index(name)
        return self.data[dataset][:, 3 * k:3 * k + 3]


@dataclass
class Validation:
    path: str
    attrs: dict
    summary: dict         # parsed summary_json
    data: dict            # "/group/.../name" -> array, as in docs/validation_h5.md
    end_effectors: list = None  # names under .../end_effectors/ (a system with several)

    def has(self, name):
        return name in self.data

    def summary_value(self, *keys):
        """summary_json[keys[0]][keys[1]]...; a missing key is an error in the file."""
        node = self.summary
        for i, key in enumerate(keys):
            if not isinstance(node, dict) or key not in node:
                raise ReportError(self.path, "summary_json lacks " + ".".join(keys[: i + 1]))
            node = node[key]
        return node


def load_log(path):
    with H5Input(path, "log") as h5:
        if h5.attr("format", default="spacehil-run-log") != "spacehil-run-log":
            h5.fail(f"not a spacehil run log (format {h5.attr('format')!r})")
        data = {name: h5.array(name, shape) for name, shape in LOG_DATASETS.items()}
        data["faults"] = h5.array("faults", ("N",), dtype=np.uint32)
        data["columns"] = {name: _columns(h5, name) for name in LOG_DATASETS}
        attrs = h5.attrs()
        names = end_effector_names(attrs)
        if len(names) > 1:
            for name in END_EFFECTOR_DATASETS:
                data[name] = h5.array(name, ("N", 3 * len(names)))
        if "scenario_yaml" not in attrs:
            h5.fail("root attribute scenario_yaml is missing")
        if data["t"].size < 2 or np.any(np.diff(data["t"]) < 0):
            h5.fail("dataset t must hold at least two non-decreasing times")
        return Log(path=str(path), attrs=attrs, data=data)


def _columns(h5, name):
    cols = h5.attr("columns", default="", obj=name)
    return [c.strip() for c in cols.split(",")] if cols else []


def _validation_datasets(has_friction):
    """The contract as name -> shape; N, J are the log's, K the free-floating grid, P peaks."""
    spec = {
        "/approximation/t": ("N",),
        "/approximation/theta_measured": ("N", "J"),
        "/approximation/noise_sigma": ("J",),
        "/approximation/spline/lambda": ("J",),
        "/free_floating/t": ("K",),
        "/free_floating/tau_drive": ("K", "J"),
        "/free_floating/diff/ee_rotation_angle": ("K",),
        "/free_floating/diff/s_rotation_angle": ("K",),
        "/torque/t": ("N",),
        "/torque/period": ("N",),
        "/torque/compute_time": ("N",),
    }
    for approx in APPROXIMATIONS:
        for q in ("theta", "dtheta", "ddtheta", "error"):
            spec[f"/approximation/{approx}/{q}"] = ("N", "J")
    for q, (cols, _unit) in FREE_FLOATING_QUANTITIES.items():
        for kind in ("sim", "hil", "diff"):
            spec[f"/free_floating/{kind}/{q}"] = ("K", cols)
    torques = ["tau_id", "tau_mujoco", "tau_measured", "diff"]
    if has_friction:
        torques += ["tau_id_friction", "diff_friction"]
    for q in torques:
        spec[f"/torque/{q}"] = ("N", "J")
    return spec


PEAK_DATASETS = ("t", "joint", "value", "near_long_iteration")

# Optional parts (docs/validation_h5.md): read and checked when present, else left out of the
# figures and tables.
OPTIONAL_DATASETS = {
    "/approximation/spline_simulation/theta": ("N", "J"),
    "/approximation/spline_simulation/error": ("N", "J"),
    "/approximation/spline_simulation/lambda": ("J",),
    "/free_floating/momentum": ("K", 6),
    "/torque/long_iteration_t": ("L",),
}
POLYNOMIAL_SIMULATION = "/free_floating_polynomial"
# An emulation run's comparison with the pure simulation in microgravity (optional as a whole).
EMULATION_REFERENCE = "/emulation_reference"
EMULATION_REFERENCE_DATASETS = {
    "t": ("E",), "theta_emulated": ("E", "J"), "theta_pure": ("E", "J"),
    "r_ee_emulated_ine": ("E", 3), "r_ee_pure_ine": ("E", 3), "ee_distance": ("E",),
    "joint_error": ("E",), "satellite_distance": ("E",), "normal_force_pure": ("E",),
    "penetration_pure": ("E",), "kinetic_energy_emulated": ("E",), "kinetic_energy_pure": ("E",),
}


def _polynomial_simulation_datasets():
    """The simulation driven by the paper's polynomial: /free_floating's layout, own grid KP."""
    spec = {f"{POLYNOMIAL_SIMULATION}/t": ("KP",),
            f"{POLYNOMIAL_SIMULATION}/diff/ee_rotation_angle": ("KP",),
            f"{POLYNOMIAL_SIMULATION}/diff/s_rotation_angle": ("KP",)}
    for q, (cols, _unit) in FREE_FLOATING_QUANTITIES.items():
        for kind in ("sim", "hil", "diff"):
            spec[f"{POLYNOMIAL_SIMULATION}/{kind}/{q}"] = ("KP", cols)
    return spec


def _end_effector_datasets(names, polynomial):
    """Every end effector's pose in each simulation group (a system with several)."""
    spec = {}
    for g, k in [("/free_floating", "K")] + ([(POLYNOMIAL_SIMULATION, "KP")] if polynomial else []):
        for name in names:
            for kind in ("sim", "hil", "diff"):
                for q in ("r_ee_ine", "Theta_ee_ine"):
                    spec[f"{g}/{kind}/end_effectors/{name}/{q}"] = (k, 3)
            spec[f"{g}/diff/end_effectors/{name}/ee_rotation_angle"] = (k,)
    return spec


def load_validation(path, log):
    """The validation file, checked against the contract and against the log it came from."""
    dims = {"N": log.data["t"].size, "J": log.n_joints}
    with H5Input(path, "validation file", dims=dims) as h5:
        attrs = h5.attrs()
        if attrs.get("format") == "spacehil-run-log":
            h5.fail("is a run log, not a validation file (spacehil validate writes that)")
        summary = _summary(h5, attrs)
        has_friction = h5.has("/torque/tau_id_friction") or h5.has("/torque/diff_friction")
        data = {name: h5.array(name, shape)
                for name, shape in _validation_datasets(has_friction).items()}
        for name in PEAK_DATASETS:
            data[f"/torque/peaks/{name}"] = h5.array(f"/torque/peaks/{name}", ("P",),
                                                     allow_empty=True)
        for name, shape in OPTIONAL_DATASETS.items():
            if h5.has(name):
                data[name] = h5.array(name, shape, allow_empty=shape == ("L",))
        if h5.has(f"{POLYNOMIAL_SIMULATION}/t"):
            # Optional as a whole, complete when present.
            for name, shape in _polynomial_simulation_datasets().items():
                data[name] = h5.array(name, shape)
        if h5.has(f"{EMULATION_REFERENCE}/t"):
            for name, shape in EMULATION_REFERENCE_DATASETS.items():
                data[f"{EMULATION_REFERENCE}/{name}"] = h5.array(f"{EMULATION_REFERENCE}/{name}", shape)
        for name, shape in _end_effector_datasets(end_effector_names(attrs),
                                                  h5.has(f"{POLYNOMIAL_SIMULATION}/t")).items():
            data[name] = h5.array(name, shape)
        if not np.allclose(data["/approximation/t"], log.data["t"], rtol=0, atol=1e-9):
            h5.fail(f"/approximation/t differs from the log's t: made from another log "
                    f"than {log.path}?")
        return Validation(path=str(path), attrs=attrs, summary=summary, data=data,
                          end_effectors=end_effector_names(attrs))


def _summary(h5, attrs):
    if "summary_json" not in attrs:
        h5.fail("root attribute summary_json is missing")
    try:
        summary = json.loads(attrs["summary_json"])
    except (TypeError, ValueError) as e:
        h5.fail(f"root attribute summary_json is not valid JSON ({e})")
    if not isinstance(summary, dict):
        h5.fail("root attribute summary_json is not a JSON object")
    return summary
