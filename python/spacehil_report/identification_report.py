"""`spacehil report MODEL.identification.json`: the page of an identification (docs/identification.md).

    PYTHONPATH=python /usr/bin/python3 -m spacehil_report.identification_report \
        --results MODEL.identification.json --out REPORT_DIR

Reads the results file `spacehil identify` writes. Writes REPORT_DIR/index.html with the
torque-prediction table (RMS and max per joint, prior vs identified, on the validation logs or
else the identification data), torques.png (measured, prior and identified torques per joint
over time) and rms.png (RMS per joint, prior vs identified vs the torque-noise estimate), and the
base-parameter table (prior, WLS +- std, consistent).
Exit codes: 0 written, 2 bad input (one line on stderr), 1 internal error.
"""
import argparse
import datetime
import json
import os
import sys
import traceback

import numpy as np

from . import html_page as hp


def _figures(res, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pred = res["predictions"][0]
    t = np.asarray(pred["t"])
    meas = np.asarray(pred["tau_measured"])
    prior = np.asarray(pred["tau_prior"])
    ident = np.asarray(pred["tau_identified"])
    n = meas.shape[1]
    fig, axes = plt.subplots(n, 1, figsize=(9, 1.6 * n), sharex=True)
    for j, ax in enumerate(np.atleast_1d(axes)):
        ax.plot(t, meas[:, j], color="0.6", lw=0.6, label="measured")
        ax.plot(t, prior[:, j], color="tab:red", lw=1.0, label="prior")
        ax.plot(t, ident[:, j], color="tab:blue", lw=1.0, ls="--", label="identified")
        ax.set_ylabel(f"$\\tau_{j + 1}$ [N m]")
    np.atleast_1d(axes)[0].legend(loc="upper right", ncol=3, fontsize=8)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle("Joint torques of " + os.path.basename(pred["source"]) +
                 (" (validation, not identified from)" if pred["is_validation"] else " (identification data)"))
    fig.tight_layout()
    fig.savefig(os.path.join(out, "torques.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 3.2))
    x = np.arange(n)
    ax.bar(x - 0.2, pred["rms_prior"], 0.4, color="tab:red", label="prior")
    ax.bar(x + 0.2, pred["rms_identified"], 0.4, color="tab:blue", label="identified")
    ax.plot(x, res["sigma_torque"], "k_", ms=18, mew=2, label="noise (identification residual)")
    ax.set_xticks(x, [f"joint {j + 1}" for j in range(n)])
    ax.set_ylabel("torque error RMS [N m]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "rms.png"), dpi=110)
    plt.close(fig)


def build(res):
    parts = [f"<h1>Identification: {hp.esc(res['prior'])}</h1>"]
    parts.append(hp.kv_table([
        ("identified from", ", ".join(res["logs"])),
        ("validated on", ", ".join(res["validation_logs"]) or "(the identification data)"),
        ("samples", res["samples"]),
        ("base parameters", f"{len(res['base_names'])} of {len(res['full_names'])}"),
        ("condition number (scaled base regressor)", f"{res['condition_number']:.4g}"),
        ("model written", res["written"] + " estimate; physical: " + str(res[res["written"]]["physical"])),
        ("least squares physical", str(res["wls"]["physical"]) + " (the prior-nearest arm with the WLS base parameters)"),
        ("time", f"{res['seconds']:.2f} s"),
    ]))
    for pred in res["predictions"]:
        n = len(pred["rms_prior"])
        rows = []
        for name, key in (("prior", "prior"), ("identified", "identified")):
            rows.append([name + " RMS"] + [f"{v:.3f}" for v in pred["rms_" + key]])
            rows.append([name + " max"] + [f"{v:.2f}" for v in pred["max_" + key]])
        parts.append(f"<h2>Torque prediction [N m]: {hp.esc(os.path.basename(pred['source']))}</h2>")
        parts.append(hp.table([""] + [f"joint {j + 1}" for j in range(n)], rows))
    parts.append("<img src='rms.png' alt='RMS per joint'><br><img src='torques.png' alt='torques'>")
    rows = []
    for k, name in enumerate(res["base_names"]):
        rows.append([name, f"{res['prior_base'][k]:.5g}", f"{res['wls']['base'][k]:.5g}",
                     f"{res['wls']['base_std'][k]:.2g}", f"{res['consistent']['base'][k]:.5g}"])
    parts.append("<h2>Base parameters</h2>")
    parts.append(hp.table(["base parameter", "prior", "WLS", "+- std", "consistent"], rows))
    parts.append(f"<p>Made {datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}.</p>")
    return hp.page("spacehil identification", "\n".join(parts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    try:
        with open(a.results, encoding="utf-8") as f:
            res = json.load(f)
        if not res.get("predictions"):
            raise ValueError("no torque predictions in the file")
    except (OSError, ValueError, KeyError) as e:
        print(f"spacehil report: {a.results}: {e}", file=sys.stderr)
        return 2
    try:
        os.makedirs(a.out, exist_ok=True)
        _figures(res, a.out)
        with open(os.path.join(a.out, "index.html"), "w", encoding="utf-8") as f:
            f.write(build(res))
    except Exception:  # noqa: BLE001 - internal error: show the trace
        traceback.print_exc()
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
