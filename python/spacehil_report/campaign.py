"""The figure of a campaign (`spacehil campaign`, docs/campaigns.md): DIR/campaign.png and .svg.

Left: the final position error of every completed run as a histogram (log axis), the criterion's
bound marked. Right: that error against the dispersed input that drives it most (largest
|Spearman rho|), failed runs marked. Reads DIR/results.csv only (numpy, matplotlib).

    /usr/bin/python3 -m spacehil_report.campaign DIR
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

OUTCOME = "final_position_error_m"


def read(dirname):
    with open(os.path.join(dirname, "results.csv"), newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def main(argv):
    if len(argv) != 1:
        print("usage: python3 -m spacehil_report.campaign DIR", file=sys.stderr)
        return 2
    d = argv[0]
    header, rows = read(d)
    col = {name: i for i, name in enumerate(header)}
    inputs = header[col["seed"] + 1:col["status"]]
    status = np.array([r[col["status"]] for r in rows])
    passed = np.array([r[col["pass"]] == "1" for r in rows])
    err = np.array([float(r[col[OUTCOME]]) for r in rows])
    done = (status == "completed") & np.isfinite(err)

    best, best_rho = None, 0.0
    for name in inputs:
        x = np.array([float(r[col[name]]) for r in rows])
        ok = done & np.isfinite(x)
        if ok.sum() >= 3 and np.ptp(x[ok]) > 0 and np.ptp(err[ok]) > 0:
            rho = stats.spearmanr(x[ok], err[ok]).statistic
            if math.isfinite(rho) and abs(rho) > abs(best_rho):
                best, best_rho = name, rho

    fig, (a, b) = plt.subplots(1, 2, figsize=(9.5, 3.6))
    e_mm = err[done] * 1e3
    if e_mm.size:
        lo, hi = max(e_mm.min(), 1e-6), max(e_mm.max(), 1e-6)
        wide = hi > 20 * lo  # a log axis only where the errors span decades
        bins = np.geomspace(lo / 1.2, hi * 1.2, 25) if wide else 20
        a.hist(e_mm, bins=bins, color="tab:blue", alpha=0.8)
        if wide:
            a.set_xscale("log")
    a.set_xlabel("final position error [mm]")
    a.set_ylabel("runs")
    a.set_title(f"{done.sum()} completed of {len(rows)} runs; {passed.sum()} passed all criteria")
    if best is not None:
        x = np.array([float(r[col[best]]) for r in rows])
        m = done & passed
        f = done & ~passed
        b.scatter(x[m], err[m] * 1e3, s=14, color="tab:blue", label="passed")
        b.scatter(x[f], err[f] * 1e3, s=22, marker="x", color="tab:red", label="failed a criterion")
        b.set_xlabel(best)
        b.set_ylabel("final position error [mm]")
        b.set_title(f"most sensitive input (Spearman rho {best_rho:+.2f})")
        b.legend(loc="best")
    else:
        b.text(0.5, 0.5, "no dispersed input varies with the error", ha="center", va="center")
        b.set_axis_off()
    fig.suptitle(f"campaign {os.path.basename(os.path.normpath(d))}", fontsize=9)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(d, f"campaign.{ext}"), dpi=120)
    plt.close(fig)
    print(os.path.join(d, "campaign.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
