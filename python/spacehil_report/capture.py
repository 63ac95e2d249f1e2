"""The figure of a capture run (docs/capture.md): DIR/capture.png and .svg from a run log.

    /usr/bin/python3 -m spacehil_report.capture RUN.h5 --out DIR

Panels: the fixture's position and attitude relative to the end effector against time (log
scale), the phase timeline, servicer + target momentum relative to its initial value and the
kinetic energy across the grasp, the target's rate relative to the servicer (detumbling) and the
servicer's attitude excursion. Exit status 2 when the log holds no capture.
"""
import argparse
import os
import sys

import h5py
import numpy as np

PHASES = ["off", "approach", "synchronise", "final approach", "grasp", "detumble", "done",
          "retreat", "aborted"]


def read(path):
    data = {}

    def visit(name, obj):
        if isinstance(obj, h5py.Dataset) and obj.ndim >= 1:
            data[name.split("/")[-1]] = obj[()]

    with h5py.File(path, "r") as f:
        f.visititems(visit)
    return data


def quat_angle(q, q0):
    """Angle of the rotation between unit quaternions (rows of q) and q0."""
    d = np.abs(q @ q0)
    return 2.0 * np.arccos(np.clip(d, -1.0, 1.0))


def has_capture(d):
    """True when the log's datasets (read()) hold a capture: a phase other than off."""
    return "capture_phase" in d and bool(np.any(d["capture_phase"]))


def grasp_time(d):
    """Time of the first cycle in the grasp phase, or None."""
    grasp = d["t"][d["capture_phase"].astype(int) == 4]
    return float(grasp[0]) if len(grasp) else None


def capture_figure(d, title):
    """The six panels (module docstring) as a matplotlib figure."""
    import matplotlib.pyplot as plt

    t = d["t"]
    ph = d["capture_phase"].astype(int)
    pe = d["capture_pose_error"]
    e_pos = np.linalg.norm(pe[:, :3], axis=1)
    e_rot = np.linalg.norm(pe[:, 3:], axis=1)
    h = d["momentum"]
    h0 = h[0]
    scale = max(np.linalg.norm(h0), 1e-300)
    dh = np.linalg.norm(h - h0, axis=1) / scale
    T = d["kinetic_energy"]
    w_rel = np.linalg.norm(d["omega_target_ine"] - d["omega_s_ine"], axis=1)
    att = quat_angle(d["q_ine_sat"], d["q_ine_sat"][0])
    t_g = grasp_time(d)

    fig, ax = plt.subplots(3, 2, figsize=(10.5, 8.0), sharex=True)
    tiny = 1e-9
    ax[0, 0].semilogy(t, np.maximum(e_pos, tiny) * 1e3, label="position [mm]")
    ax[0, 0].semilogy(t, np.maximum(e_rot, tiny) * 180 / np.pi, label="attitude [deg]")
    ax[0, 0].set_title("fixture relative to the end effector")
    ax[0, 0].legend(fontsize=8)
    ax[0, 1].step(t, ph, where="post")
    ax[0, 1].set_yticks(range(1, 9))
    ax[0, 1].set_yticklabels(PHASES[1:], fontsize=7)
    ax[0, 1].set_title("phase")
    ax[1, 0].semilogy(t, np.maximum(dh, 1e-18))
    ax[1, 0].set_title("servicer + target momentum: |h - h(0)| / |h(0)|")
    ax[1, 1].plot(t, T * 1e3)
    ax[1, 1].set_title("kinetic energy, servicer + target [mJ]")
    ax[2, 0].plot(t, w_rel * 180 / np.pi)
    ax[2, 0].set_title("target rate relative to the servicer [deg/s]")
    ax[2, 1].plot(t, att * 180 / np.pi)
    ax[2, 1].set_title("servicer attitude excursion [deg]")
    for a_ in ax.flat:
        if t_g is not None:
            a_.axvline(t_g, color="0.5", lw=0.8, ls="--")
        a_.grid(True, alpha=0.3)
    for a_ in ax[2]:
        a_.set_xlabel("time [s]")
    fig.suptitle(title + ("" if t_g is None else f" (grasp at {t_g:.2f} s)"))
    fig.tight_layout()
    return fig


def main(argv=None):
    ap = argparse.ArgumentParser(prog="spacehil_report.capture")
    ap.add_argument("log")
    ap.add_argument("--out", default=None)
    a = ap.parse_args(argv)
    d = read(a.log)
    if not has_capture(d):
        print(f"{a.log}: no capture in this run log", file=sys.stderr)
        return 2
    import matplotlib
    matplotlib.use("Agg")

    fig = capture_figure(d, os.path.basename(a.log))
    out = a.out or os.path.dirname(os.path.abspath(a.log))
    os.makedirs(out, exist_ok=True)
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(out, f"capture.{ext}"), dpi=110)
    print(os.path.join(out, "capture.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
