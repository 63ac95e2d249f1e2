"""DEVELOPMENT FIXTURE GENERATOR -- not a validation, never used by the report itself.

Writes a file with the exact layout of docs/validation_h5.md from a real run log, filled with
*plausible* numbers so the report can be developed and tested before (or independently of)
`spacehil validate`:

- the approximations are real (numpy 5th-order least squares, scipy smoothing spline with the
  smoothing chosen so that the residual matches the noise estimated from the data);
- the "open-loop simulation" is the HIL log delayed by one control period plus a slow drift,
  NOT a free-floating simulation (the "polynomial-driven" one: four periods, 20 x the drift);
- "inverse-dynamics" torques are the measured torques smoothed plus a term proportional to the
  numerical joint acceleration (which gives peaks after long loop iterations, as in the paper),
  NOT a dynamics computation.

The file carries a root attribute `fixture` saying so; the report prints a warning banner when
it sees it.

    PYTHONPATH=python /usr/bin/python3 -m spacehil_report.devtools.fake_validation RUN.h5 \
        [--out RUN.validation.h5] [--friction]
"""
import argparse
import datetime
import json
import os
import sys

import h5py
import numpy as np
from scipy.interpolate import make_smoothing_spline

from ..data import FAULT_LONG_ITERATION, load_log

FIXTURE_NOTE = ("spacehil_report.devtools.fake_validation: development fixture with plausible "
                "numbers, NOT a validation")
GRID_STEP = 0.005  # s, the paper's BS3 step (docs/validation_h5.md)
JOINT_COLUMNS = "1,2,3,4,5,6,7"


def _write(f, name, data, unit, description, columns=None):
    ds = f.create_dataset(name, data=np.asarray(data))
    ds.attrs["unit"] = unit
    ds.attrs["description"] = description
    if columns:
        ds.attrs["columns"] = columns


def _noise_sigma(theta):
    # Second differences cancel the smooth motion; their spread is sqrt(6) sigma for white noise.
    d2 = np.diff(theta, n=2, axis=0)
    mad = np.median(np.abs(d2 - np.median(d2, axis=0)), axis=0)
    return np.maximum(1.4826 * mad / np.sqrt(6.0), 1e-12)


def _smoothing_spline(t, y, sigma):
    """Largest smoothing whose residual RMS stays at the noise level (discrepancy principle)."""
    lo, hi = -12.0, 4.0
    best = (10.0 ** lo, make_smoothing_spline(t, y, lam=10.0 ** lo))
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        spl = make_smoothing_spline(t, y, lam=10.0 ** mid)
        if np.sqrt(np.mean((spl(t) - y) ** 2)) <= sigma:
            lo, best = mid, (10.0 ** mid, spl)
        else:
            hi = mid
    return best


def _approximations(t, theta):
    sigma = _noise_sigma(theta)
    out = {"polynomial": {k: np.empty_like(theta) for k in ("theta", "dtheta", "ddtheta")},
           "spline": {k: np.empty_like(theta) for k in ("theta", "dtheta", "ddtheta")}}
    out["spline_simulation"] = {"theta": np.empty_like(theta)}
    lam = np.empty(theta.shape[1])
    lam_sim = np.empty(theta.shape[1])
    for j in range(theta.shape[1]):
        poly = np.polynomial.Polynomial.fit(t, theta[:, j], 5)
        lam[j], spl = _smoothing_spline(t, theta[:, j], sigma[j])
        # Stand-in for the simulation's smoothing floor: a smoothing of at least 1e-6.
        lam_sim[j] = max(lam[j], 1e-6)
        out["spline_simulation"]["theta"][:, j] = make_smoothing_spline(
            t, theta[:, j], lam=lam_sim[j])(t)
        for approx, f, d1, d2 in (("polynomial", poly, poly.deriv(1), poly.deriv(2)),
                                  ("spline", spl, spl.derivative(1), spl.derivative(2))):
            out[approx]["theta"][:, j] = f(t)
            out[approx]["dtheta"][:, j] = d1(t)
            out[approx]["ddtheta"][:, j] = d2(t)
    for approx in out.values():
        approx["error"] = approx["theta"] - theta
    return out, lam, lam_sim, sigma


def _zyx_matrix(angles):
    z, y, x = angles[:, 0], angles[:, 1], angles[:, 2]
    cz, sz, cy, sy, cx, sx = np.cos(z), np.sin(z), np.cos(y), np.sin(y), np.cos(x), np.sin(x)
    r = np.empty((len(z), 3, 3))
    r[:, 0] = np.stack([cz * cy, cz * sy * sx - sz * cx, cz * sy * cx + sz * sx], axis=1)
    r[:, 1] = np.stack([sz * cy, sz * sy * sx + cz * cx, sz * sy * cx - cz * sx], axis=1)
    r[:, 2] = np.stack([-sy, cy * sx, cy * cx], axis=1)
    return r


def _rotation_angle(a, b):
    rel = np.einsum("kji,kjl->kil", _zyx_matrix(a), _zyx_matrix(b))
    return np.arccos(np.clip((np.trace(rel, axis1=1, axis2=2) - 1.0) / 2.0, -1.0, 1.0))


def _wrap(a):
    return np.pi - np.mod(np.pi - a, 2.0 * np.pi)


def _resample(t_log, values, t_grid, angles):
    v = np.unwrap(values, axis=0) if angles else values
    out = np.stack([np.interp(t_grid, t_log, v[:, c]) for c in range(v.shape[1])], axis=1)
    return _wrap(out) if angles else out


def _free_floating(log, grid, lag, drift_scale=1.0):
    """HIL at the grid, and a fake "simulation": HIL delayed by `lag` plus a slow drift."""
    t = log.data["t"]
    quantities = {"r_ee_ine": False, "Theta_ee_ine": True, "r_s_ine": False, "Theta_s_ine": True,
                  "theta": False}
    hil, sim = {}, {}
    for q, angles in quantities.items():
        values = log.data["theta_measured" if q == "theta" else q]
        hil[q] = _resample(t, values, grid, angles)
        drift = (grid / max(grid[-1], 1e-9))[:, None] * (2e-4 if angles else 1e-4) * drift_scale
        sim[q] = _resample(t, values, np.maximum(grid - lag, 0.0), angles) + drift
    diff = {q: (_wrap(sim[q] - hil[q]) if angles else sim[q] - hil[q])
            for q, angles in quantities.items()}
    diff["ee_rotation_angle"] = _rotation_angle(sim["Theta_ee_ine"], hil["Theta_ee_ine"])
    diff["s_rotation_angle"] = _rotation_angle(sim["Theta_s_ine"], hil["Theta_s_ine"])
    return hil, sim, diff


def _long_iterations(log):
    period = log.data["period"]
    nominal = float(log.attrs.get("control_period", np.median(period[1:])))
    flagged = (log.data["faults"] & FAULT_LONG_ITERATION) != 0
    return (period > 1.5 * nominal) | np.roll(flagged, 1), nominal


def _torques(log, spline, friction):
    t, tau = log.data["t"], log.data["tau_measured"]
    kernel = np.ones(5) / 5.0
    smooth = np.stack([np.convolve(np.pad(tau[:, j], 2, mode="edge"), kernel, mode="valid")
                       for j in range(tau.shape[1])], axis=1)
    ddtheta_fd = np.gradient(np.gradient(log.data["theta_measured"], t, axis=0), t, axis=0)
    inertia = np.array([0.6, 0.6, 0.3, 0.3, 0.05, 0.05, 0.01])[: tau.shape[1]]
    tau_id = smooth + inertia * ddtheta_fd
    out = {"tau_id": tau_id, "tau_mujoco": tau_id + 1e-9 * np.sin(t)[:, None],
           "tau_measured": tau, "diff": tau - tau_id}
    if friction:
        dtheta = spline["dtheta"]
        out["tau_id_friction"] = tau_id + 0.3 * dtheta + 0.2 * np.tanh(dtheta / 0.01)
        out["diff_friction"] = tau - out["tau_id_friction"]
    return out


def _peaks(t, diff, long_mask, window):
    """Local maxima of |diff| far above its robust spread, and whether a long iteration precedes."""
    rows = []
    long_times = t[long_mask]
    for j in range(diff.shape[1]):
        a = np.abs(diff[:, j] - np.median(diff[:, j]))
        threshold = max(8.0 * 1.4826 * np.median(a), 0.3 * a.max(), 1e-6)
        last = -np.inf
        for i in np.flatnonzero(a > threshold):
            lo, hi = max(i - 1, 0), min(i + 2, len(a))
            if a[i] == a[lo:hi].max() and t[i] - last > 0.1:
                near = np.any((long_times <= t[i]) & (long_times >= t[i] - window))
                rows.append((t[i], j + 1, diff[i, j], 1.0 if near else 0.0))
                last = t[i]
    rows.sort()
    return np.array(rows, dtype=float).reshape(-1, 4)


def _stats(x, axis=0):
    return {"max_abs": np.max(np.abs(x), axis=axis).tolist(),
            "rms": np.sqrt(np.mean(x ** 2, axis=axis)).tolist()}


def _comparison_summary(diff):
    ff = {}
    for q in ("r_ee_ine", "Theta_ee_ine", "r_s_ine", "Theta_s_ine", "theta"):
        ff[q] = dict(_stats(diff[q]), unit="m" if q.startswith("r_") else "rad")
    ff["ee_position_max_m"] = float(np.max(np.linalg.norm(diff["r_ee_ine"], axis=1)))
    ff["ee_rotation_angle_max_rad"] = float(np.max(diff["ee_rotation_angle"]))
    ff["s_rotation_angle_max_rad"] = float(np.max(diff["s_rotation_angle"]))
    ff["momentum_max"] = 0.0
    return ff


def _summary(approx, sigma, diff, poly_diff, torques, peaks, long_count, settings):
    torque = {"diff": {"max_abs_Nm": _stats(torques["diff"])["max_abs"],
                       "rms_Nm": _stats(torques["diff"])["rms"]},
              "mujoco_vs_id_max_abs_Nm":
                  np.max(np.abs(torques["tau_mujoco"] - torques["tau_id"]), axis=0).tolist(),
              "peaks": {"count": int(len(peaks)), "near_long_iteration": int(peaks[:, 3].sum()),
                        "long_iterations": int(long_count)},
              "measured": bool(np.abs(torques["tau_measured"]).max() > 0.0)}
    if "diff_friction" in torques:
        s = _stats(torques["diff_friction"])
        torque["diff_friction"] = {"max_abs_Nm": s["max_abs"], "rms_Nm": s["rms"]}
    ff = _comparison_summary(diff)
    return {
        "approximation": {a: {"max_abs_rad": _stats(approx[a]["error"])["max_abs"],
                              "rms_rad": _stats(approx[a]["error"])["rms"]}
                          for a in ("polynomial", "spline", "spline_simulation")}
        | {"noise_sigma_rad": sigma.tolist()},
        "free_floating": ff,
        "free_floating_polynomial": _comparison_summary(poly_diff),
        "torque": torque,
        "verdict": {"ee_position_max_m": ff["ee_position_max_m"],
                    "ee_rotation_max_rad": ff["ee_rotation_angle_max_rad"],
                    "sat_rotation_max_rad": ff["s_rotation_angle_max_rad"],
                    "noise_injected": settings["noise"], "delay_injected": settings["delay"],
                    "notes": ["development fixture: these numbers are not a validation"]},
    }


def _write_comparison(f, g, grid, comparison, tau_drive):
    hil, sim, diff = comparison
    _write(f, f"{g}/t", grid, "s", "validation grid")
    _write(f, f"{g}/tau_drive", tau_drive, "N m", "fake driving torques", JOINT_COLUMNS)
    _write(f, f"{g}/momentum", np.zeros((grid.size, 6)), "kg m/s (1-3), kg m^2/s (4-6)",
           "fake momentum")
    for kind, group in (("sim", sim), ("hil", hil), ("diff", diff)):
        for q, values in group.items():
            cols = {"r": "x,y,z", "T": "z,y,x"}.get(q[0], JOINT_COLUMNS)
            unit = "m" if q.startswith("r_") else "rad"
            _write(f, f"{g}/{kind}/{q}", values, unit, f"{kind} {q} (fixture)",
                   None if values.ndim == 1 else cols)


def _injected(log):
    """The verdict's noise/delay flags, from the scenario as spacehil validate reads it."""
    from ..scenario import parse_scenario_yaml
    s = parse_scenario_yaml(log.attrs.get("scenario_yaml", ""))
    tb, fl = s.get("testbed", {}), s.get("faults", {})
    noise = tb.get("kind") == "mujoco" and any(
        float(tb.get(k, 0)) > 0 for k in ("encoder_noise_std_rad", "encoder_resolution_rad",
                                          "torque_noise_std_Nm"))
    delay = fl.get("profile", "none") != "none" or any(
        float(fl.get(k, 0)) > 0 for k in ("command_delay_cycles", "command_delay_jitter_cycles",
                                          "drop_probability", "long_iteration_probability"))
    return {"noise": bool(noise), "delay": bool(delay)}


def generate(log_path, out_path, friction=False):
    log = load_log(log_path)
    t, theta = log.data["t"], log.data["theta_measured"]
    approx, lam, lam_sim, sigma = _approximations(t, theta)
    grid = np.arange(0.0, t[-1] + 1e-9, GRID_STEP)
    long_mask, nominal = _long_iterations(log)
    comparisons = {"/free_floating": _free_floating(log, grid, lag=nominal),
                   "/free_floating_polynomial": _free_floating(log, grid, lag=4 * nominal,
                                                               drift_scale=20.0)}
    torques = _torques(log, approx["spline"], friction)
    peaks = _peaks(t, torques["diff"], long_mask, window=3.0 * nominal)
    summary = _summary(approx, sigma, comparisons["/free_floating"][2],
                       comparisons["/free_floating_polynomial"][2], torques, peaks,
                       long_mask.sum(), _injected(log))
    with h5py.File(out_path, "w") as f:
        f.attrs.update({"spacehil_version": "fixture", "source_log": str(log_path),
                        "created_utc": datetime.datetime.utcnow().strftime("%Y-%m-%dT%H:%M:%SZ"),
                        "scenario_name": str(log.attrs.get("scenario_name", "")),
                        "summary_json": json.dumps(summary),
                        "approximation_default": "smoothing_spline", "fixture": FIXTURE_NOTE,
                        "simulation_cutoff_hz": "10", "spline_pad_mode": "rest"})
        _write(f, "/approximation/t", t, "s", "log sample times")
        _write(f, "/approximation/theta_measured", theta, "rad", "measured joint angles",
               JOINT_COLUMNS)
        for name, a in approx.items():
            for q, unit in (("theta", "rad"), ("dtheta", "rad/s"), ("ddtheta", "rad/s^2"),
                            ("error", "rad")):
                if q in a:
                    _write(f, f"/approximation/{name}/{q}", a[q], unit, f"{name} {q}",
                           JOINT_COLUMNS)
        _write(f, "/approximation/spline/lambda", lam, "s^3", "smoothing parameter",
               JOINT_COLUMNS)
        _write(f, "/approximation/spline_simulation/lambda", lam_sim, "s^3",
               "smoothing parameter", JOINT_COLUMNS)
        _write(f, "/approximation/noise_sigma", sigma, "rad", "noise estimate", JOINT_COLUMNS)
        for g, comparison in comparisons.items():
            _write_comparison(f, g, grid, comparison,
                              approx["spline"]["ddtheta"][np.searchsorted(t, grid).clip(
                                  0, len(t) - 1)])
        _write(f, "/torque/t", t, "s", "log sample times")
        for q, values in torques.items():
            _write(f, f"/torque/{q}", values, "N m", f"{q} (fixture)", JOINT_COLUMNS)
        for k, (q, unit) in enumerate((("t", "s"), ("joint", "1"), ("value", "N m"),
                                       ("near_long_iteration", "1"))):
            _write(f, f"/torque/peaks/{q}", peaks[:, k], unit, f"peak {q}")
        _write(f, "/torque/period", log.data["period"], "s", "loop period")
        _write(f, "/torque/compute_time", log.data["compute_time"], "s", "compute time")
        _write(f, "/torque/long_iteration_t", t[long_mask], "s", "end times of long iterations")
    return out_path


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("log")
    p.add_argument("--out")
    p.add_argument("--friction", action="store_true", help="add tau_id_friction/diff_friction")
    a = p.parse_args(argv)
    out = a.out or os.path.splitext(a.log)[0] + ".validation.h5"
    print(generate(a.log, out, a.friction), file=sys.stderr)


if __name__ == "__main__":
    main()
