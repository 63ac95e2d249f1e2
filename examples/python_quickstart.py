#!/usr/bin/python3
"""spacehil from Python in five steps: a model, its Dynamic Jacobian, the paper's experiment, its
log, one figure.

    cmake --build build            # builds the extension into build/python
    PYTHONPATH=build/python /usr/bin/python3 examples/python_quickstart.py --out out/quickstart

Writes OUT/paper.h5 (the same log as `spacehil run --out OUT`) and OUT/pose_error.png.
"""
import argparse
import os

import matplotlib
matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import spacehil


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/quickstart", help="output directory")
    ap.add_argument("--duration", type=float, default=None,
                    help="experiment duration [s] (default: the paper's 20 s)")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)

    # 1. The iiwa 14 on the paper's 100 kg satellite at the paper's initial configuration.
    model = spacehil.model("iiwa14")
    theta = model.theta_default                     # (7,) rad
    J_d = model.J_d(theta)                          # (6, 7), eq. 8, inertial axes
    r_ee, R_ee = model.fk(theta)                    # eq. 12, satellite at the origin
    print("end effector at %s m; manipulability of J_d %.4g"
          % (np.round(r_ee, 4), np.sqrt(np.linalg.det(J_d @ J_d.T))))

    # 2. The paper's experiment (section 4.2) on the MuJoCo virtual test-bed, as `spacehil run`.
    summary = spacehil.run(None, out=args.out, duration=args.duration)
    print("run %s: final error %.3g mm, %.3g deg; satellite drift %.1f mm; log %s"
          % (summary["status"], summary["final_position_error"] * 1e3,
             np.degrees(summary["final_orientation_error"]), summary["satellite_drift"] * 1e3,
             summary["log_path"]))

    # 3. The log as numpy arrays, with units.
    log = spacehil.read_log(summary["log_path"])
    t = log["t"]                                    # (records,) s
    e = log["error"]                                # (records, 6) [m, m, m, rad, rad, rad]
    drift = np.linalg.norm(log["r_s_ine"] - log["r_s_ine"][0], axis=1)

    # 4. One figure: the pose error decays like exp(-K t) while the satellite drifts.
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(t, np.linalg.norm(e[:, :3], axis=1) * 1e3, label="position error [mm]")
    ax.semilogy(t, np.degrees(np.linalg.norm(e[:, 3:], axis=1)), label="orientation error [deg]")
    ax.semilogy(t, np.maximum(drift * 1e3, 1e-6), label="satellite drift [mm]")
    ax.set_xlabel("t [%s]" % log.units["t"])
    ax.set_title("Paper scenario on the virtual test-bed (K = 1)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    png = os.path.join(args.out, "pose_error.png")
    fig.savefig(png, dpi=100)
    print(png)
    return 0 if summary["status"] == "completed" else 3


if __name__ == "__main__":
    raise SystemExit(main())
