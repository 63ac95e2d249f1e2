"""`spacehil report DIR/campaign.h5`: the HTML page of a campaign (docs/campaigns.md).

    PYTHONPATH=python /usr/bin/python3 -m spacehil_report.campaign_report \
        --campaign DIR/campaign.h5 --out REPORT_DIR

Reads campaign.h5 only (h5py): the table, the campaign's attributes and its statistics.
Writes REPORT_DIR/index.html (figures embedded, PNG/SVG beside it):
  histograms and empirical CDFs of the outcomes (criteria bounds marked), each criterion's
  outcome against its most sensitive inputs (failures marked), the success probability
  against the inputs that decide it most (per class of the input, 95 % Wilson intervals), the
  sensitivity matrices (first-order indices, Spearman rho), and the tables.
Exit codes: 0 written, 2 bad input (one line on stderr), 1 internal error.
"""
import argparse
import datetime
import math
import os
import sys
import traceback

import numpy as np

from . import html_page as hp
from .errors import ReportError

Z95 = 1.959963984540054


def wilson(k, n, z=Z95):
    """95 % Wilson score interval of k successes in n trials (as statistics.cpp)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def _text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def _names(attr):
    t = _text(attr)
    return [x for x in t.split(",") if x] if t else []


class Campaign:
    """campaign.h5 in memory."""

    def __init__(self, path):
        import h5py
        try:
            f = h5py.File(path, "r")
        except OSError as e:
            raise ReportError(path, f"cannot open as HDF5 ({e})")
        with f:
            if _text(f.attrs.get("format", b"")) != "spacehil-campaign":
                raise ReportError(path, "not a campaign file (root attribute format != spacehil-campaign)")
            self.path = path
            self.attrs = {k: (_text(v) if isinstance(v, (bytes, str)) else v.item() if hasattr(v, "item") else v)
                          for k, v in f.attrs.items()}
            self.inputs = _names(f.attrs["input_columns"])
            self.outcome_names = _names(f.attrs["outcome_columns"])
            self.criterion_columns = _names(f.attrs["criterion_columns"])
            self.criteria_text = [c.strip() for c in _text(f.attrs["criteria"]).split(";")]
            self.index = f["index"][()].astype(np.int64)
            self.status = np.array([_text(s) for s in f["status"][()]], dtype=object)
            self.reason = np.array([_text(s) for s in f["reason"][()]], dtype=object)
            self.passed = f["pass"][()].astype(bool)
            self.wall = f["wall_time_s"][()]
            self.x = {k: f["inputs"][k][()] for k in self.inputs}
            self.y = {k: f["outcomes"][k][()] for k in self.outcome_names}
            self.ok = {k: f["criteria"][k][()].astype(bool) for k in self.criterion_columns}
            s = f["statistics"]
            self.stats = {k: (v.item() if hasattr(v, "item") else v) for k, v in s.attrs.items()}
            self.percentiles = {k: s[k][()] for k in ("p05", "p50", "p95", "max")}
            self.matrix_rows = _names(s["spearman"].attrs["rows"]) if "spearman" in s else []
            self.spearman = s["spearman"][()] if "spearman" in s else np.zeros((0, 0))
            self.first_order = s["first_order"][()] if "first_order" in s else np.zeros((0, 0))
            # sampling: saltelli: first-order and total-effect indices per factor, with bounds
            self.saltelli = {}
            self.factors = []
            if "saltelli_total" in s:
                self.factors = _names(s["saltelli_total"].attrs["columns"])
                self.saltelli = {k: s["saltelli_" + k][()] for k in
                                 ("first_order", "first_order_low", "first_order_high",
                                  "total", "total_low", "total_high")}
        self.completed = self.status == "completed"
        self.n = self.index.size

    def bounds(self, outcome):
        """(min, max) of the criteria on an outcome, from the criteria's text."""
        lo = hi = None
        for t in self.criteria_text:
            parts = t.split()
            if len(parts) == 3 and parts[0] == outcome:  # "outcome <= b"
                hi = float(parts[2])
            elif len(parts) == 3 and parts[2] == outcome:  # "a <= outcome"
                lo = float(parts[0])
            elif len(parts) == 5 and parts[2] == outcome:  # "a <= outcome <= b"
                lo, hi = float(parts[0]), float(parts[4])
        return lo, hi

    def varying_outcomes(self):
        out = []
        for k in self.outcome_names:
            v = self.y[k][self.completed]
            v = v[np.isfinite(v)]
            if v.size >= 2 and np.ptp(v) > 0:
                out.append(k)
        return out

    def criterion_outcomes(self):
        out = []
        for t in self.criteria_text:
            for k in self.outcome_names:
                if k in t.split() and k not in out:
                    out.append(k)
        return out

    def ranked_inputs(self, row):
        """Inputs by importance for a matrix row (an outcome or "pass"): the first-order index,
        then |rho| where the index is not defined."""
        if row not in self.matrix_rows or not self.inputs:
            return []
        i = self.matrix_rows.index(row)
        s1 = np.nan_to_num(self.first_order[i], nan=-1.0)
        rho = np.nan_to_num(np.abs(self.spearman[i]), nan=-1.0)
        order = sorted(range(len(self.inputs)), key=lambda j: (-max(s1[j], 0), -rho[j]))
        return [self.inputs[j] for j in order if s1[j] > 0 or rho[j] > 0]


# ------------------------------------------------------------------ figures

def _grid(n, ncols=3, w=10.5, h=2.5):
    import matplotlib.pyplot as plt
    nrows = max(1, math.ceil(n / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(w, h * nrows), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_axis_off()
    return fig, list(axes.flat)


def _mark_bounds(ax, c, outcome, values, vertical=True):
    """The criteria bounds as dashed lines where they are near the data; a bound far beyond it
    (which would squash the data to a line) is named in the corner instead."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return
    lo, hi = v.min(), v.max()
    span = max(hi - lo, abs(hi) * 1e-12, 1e-300)
    far = []
    for b, op in zip(c.bounds(outcome), (">=", "<=")):
        if b is None:
            continue
        if lo - 2 * span <= b <= hi + 2 * span:
            (ax.axvline if vertical else ax.axhline)(b, color="tab:red", ls="--", lw=0.9)
        else:
            far.append(f"{op} {b:g}")
    if far:
        ax.set_title(ax.get_title() + f"  (bound {', '.join(far)}: off the axis)")


def fig_histograms(c, names):
    fig, axes = _grid(len(names))
    for ax, k in zip(axes, names):
        v = c.y[k][c.completed]
        v = v[np.isfinite(v)]
        ax.hist(v, bins=min(30, max(5, int(math.sqrt(v.size)) + 1)), color="tab:blue", alpha=0.8)
        ax.set_title(k)
        _mark_bounds(ax, c, k, v)
        ax.set_ylabel("runs")
    fig.suptitle(f"outcomes of the {int(c.completed.sum())} completed runs (criteria bounds dashed)")
    fig.tight_layout()
    return fig


def fig_cdfs(c, names):
    fig, axes = _grid(len(names))
    for ax, k in zip(axes, names):
        v = np.sort(c.y[k][c.completed])
        v = v[np.isfinite(v)]
        p = np.arange(1, v.size + 1) / v.size
        ax.step(v, p, where="post", color="0.15", lw=1.1)
        ax.set_title(k)
        _mark_bounds(ax, c, k, v)
        ax.set_ylim(0, 1.02)
        ax.set_ylabel("fraction of runs <= x")
    fig.suptitle("empirical CDFs of the outcomes (completed runs)")
    fig.tight_layout()
    return fig


def fig_scatter(c, outcomes, per_outcome=3):
    pairs = []
    for k in outcomes:
        for name in c.ranked_inputs(k)[:per_outcome]:
            pairs.append((k, name))
    fig, axes = _grid(max(1, len(pairs)))
    if not pairs:
        axes[0].text(0.5, 0.5, "no dispersed input varies with the outcomes", ha="center", va="center")
        axes[0].set_axis_off()
        return fig
    for ax, (k, name) in zip(axes, pairs):
        x, y = c.x[name], c.y[k]
        ok = c.completed & c.passed
        bad = c.completed & ~c.passed
        ax.scatter(x[ok], y[ok], s=10, color="tab:blue", label="passed")
        ax.scatter(x[bad], y[bad], s=22, marker="x", color="tab:red", label="failed a criterion")
        nothing = ~c.completed
        if nothing.any():  # runs with no outcome: a line at their input value
            for xi in x[nothing]:
                ax.axvline(xi, color="tab:orange", lw=0.5, alpha=0.4)
        i = c.matrix_rows.index(k)
        j = c.inputs.index(name)
        ax.set_title(f"S1 {c.first_order[i, j]:.2f}, rho {c.spearman[i, j]:+.2f}")
        _mark_bounds(ax, c, k, y[c.completed], vertical=False)
        ax.set_xlabel(name)
        ax.set_ylabel(k)
    axes[0].legend(loc="best", fontsize=7)
    fig.suptitle("criteria outcomes against their most sensitive inputs "
                 "(orange lines: runs without outcomes, e.g. refused scenarios)")
    fig.tight_layout()
    return fig


def pass_by_class(x, passed, classes=8):
    """Success fraction per class of x (equal-count classes by rank, ties together; a discrete
    input: one class per value): [(x_low, x_high, x_centre, k, n)]."""
    ok = np.isfinite(x)
    x, passed = x[ok], passed[ok]
    values = np.unique(x)
    out = []
    if values.size <= classes:
        for v in values:
            m = x == v
            out.append((v, v, v, int(passed[m].sum()), int(m.sum())))
        return out
    edges = np.quantile(x, np.linspace(0, 1, classes + 1))
    for a, b in zip(edges[:-1], edges[1:]):
        m = (x >= a) & ((x < b) | (b == edges[-1]))
        if m.any():
            out.append((a, b, float(np.median(x[m])), int(passed[m].sum()), int(m.sum())))
    return out


def fig_pass_vs_inputs(c, names):
    fig, axes = _grid(max(1, len(names)), ncols=min(3, max(1, len(names))))
    total = c.passed.mean() if c.n else float("nan")
    if not names:
        axes[0].text(0.5, 0.5, "no input changes the success probability", ha="center", va="center")
        axes[0].set_axis_off()
        return fig
    for ax, name in zip(axes, names):
        rows = pass_by_class(c.x[name], c.passed)
        xc = np.array([r[2] for r in rows])
        p = np.array([r[3] / r[4] for r in rows])
        ci = np.array([wilson(r[3], r[4]) for r in rows])
        ax.errorbar(xc, p, yerr=[p - ci[:, 0], ci[:, 1] - p], fmt="o-", color="tab:blue", capsize=3, lw=1)
        ax.axhline(total, color="0.4", ls=":", lw=0.9, label=f"all runs {100 * total:.0f} %")
        ax.set_ylim(-0.03, 1.03)
        ax.set_xlabel(name)
        ax.set_ylabel("P(pass)")
        ax.legend(loc="lower left", fontsize=7)
    fig.suptitle("success probability against the inputs that decide it most "
                 "(classes of equal count, 95 % Wilson intervals)")
    fig.tight_layout()
    return fig


def fig_sensitivity(c, rows):
    import matplotlib.pyplot as plt
    idx = [c.matrix_rows.index(r) for r in rows if r in c.matrix_rows]
    fig, axes = plt.subplots(1, 2, figsize=(10.5, 0.9 + 0.28 * max(4, len(idx)) + 0.06 * len(c.inputs)))
    for ax, (m, title, cmap, lim) in zip(axes, ((c.first_order, "first-order index S1", "viridis", (0, 1)),
                                                (c.spearman, "Spearman rho", "coolwarm", (-1, 1)))):
        data = m[idx] if len(idx) else np.zeros((1, len(c.inputs)))
        im = ax.imshow(np.ma.masked_invalid(data), cmap=cmap, vmin=lim[0], vmax=lim[1], aspect="auto")
        ax.set_yticks(range(len(idx)))
        ax.set_yticklabels([c.matrix_rows[i] for i in idx], fontsize=7)
        ax.set_xticks(range(len(c.inputs)))
        ax.set_xticklabels(c.inputs, rotation=70, ha="right", fontsize=6)
        ax.set_title(title)
        ax.grid(False)
        fig.colorbar(im, ax=ax, fraction=0.04)
    fig.tight_layout()
    return fig


def fig_saltelli(c, rows):
    """S1 and ST with their 95 % bootstrap intervals, one panel per outcome."""
    import matplotlib.pyplot as plt
    idx = [c.matrix_rows.index(r) for r in rows if r in c.matrix_rows]
    idx = [i for i in idx if np.isfinite(c.saltelli["total"][i]).any()]
    fig, axes = _grid(len(idx), ncols=2, w=10.5, h=0.6 + 0.32 * len(c.factors))
    x = np.arange(len(c.factors))
    for ax, i in zip(axes, idx):
        sl = c.saltelli
        for off, key, colour, label in ((-0.18, "first_order", "tab:blue", "S1 first order"),
                                        (0.18, "total", "tab:orange", "ST total effect")):
            v = sl[key][i]
            err = np.vstack([v - sl[key + "_low"][i], sl[key + "_high"][i] - v])
            ax.barh(x + off, v, height=0.34, color=colour, label=label,
                    xerr=np.nan_to_num(err), error_kw={"elinewidth": 0.8, "capsize": 2})
        ax.set_yticks(x)
        ax.set_yticklabels(c.factors, fontsize=6)
        ax.invert_yaxis()
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlim(-0.1, 1.1)
        ax.set_title(c.matrix_rows[i], fontsize=8)
        ax.legend(loc="best", fontsize=6)
    fig.suptitle(f"variance-based indices from Saltelli's design ({c.attrs.get('runs', '')} runs), "
                 "95 % bootstrap intervals")
    fig.tight_layout()
    return fig


# ------------------------------------------------------------------ page

class Spec:
    def __init__(self, number, stem, title, caption):
        self.number, self.stem, self.title, self.caption = number, stem, title, caption


def _g(x):
    if x is None:
        return ""
    if isinstance(x, (float, np.floating)):
        if math.isnan(x):
            return "-"
        return f"{x:.4g}"
    return str(x)


def tables(c, command):
    a, s = c.attrs, c.stats
    k, n = int(s.get("passed", 0)), int(s.get("runs", 0))
    out = ["<h2 id='campaign'>Campaign</h2>",
           hp.kv_table([("name", a.get("campaign_name", "")), ("file", a.get("campaign_file", "")),
                        ("base scenario", a.get("base", "")), ("seed", a.get("seed", "")),
                        ("sampling", a.get("sampling", "")),
                        ("runs", f"{a.get('rows', '')} in the table of {a.get('runs', '')}"),
                        ("time limit per run", f"{a.get('time_limit_s', 0):g} s" if a.get("time_limit_s") else "none"),
                        ("criteria", a.get("criteria", "")), ("spacehil", a.get("spacehil_version", "")),
                        ("written", a.get("created_utc", ""))]),
           "<h2 id='success'>Success</h2>",
           f"<p><b>{k} of {n} runs passed every criterion: "
           f"{100 * k / n if n else 0:.1f} %</b>, 95 % Wilson interval "
           f"[{100 * s.get('pass_ci_low', 0):.1f}, {100 * s.get('pass_ci_high', 1):.1f}] %.</p>"]
    statuses, counts = np.unique(c.status, return_counts=True) if c.n else ([], [])
    out.append(hp.table(["status", "runs"], [(st, int(m)) for st, m in zip(statuses, counts)]))
    crit = [(t, int(c.ok[col].sum()), n) for t, col in zip(c.criteria_text, c.criterion_columns)]
    out.append(hp.table(["criterion", "runs that meet it", "of"], crit))
    out.append("<h2 id='outcomes'>Outcomes</h2><p>Percentiles over the completed runs.</p>")
    p = c.percentiles
    out.append(hp.table(["outcome", "p5", "p50", "p95", "max"],
                        [(name, _g(p["p05"][i]), _g(p["p50"][i]), _g(p["p95"][i]), _g(p["max"][i]))
                         for i, name in enumerate(c.outcome_names)]))
    out.append("<h2 id='sensitivity'>Sensitivity</h2><p>Per outcome (and for success, <i>pass</i>): "
               "the input of the largest first-order index S1 = Var(E[Y|X])/Var(Y), the share of the "
               "outcome's variance the input alone explains, estimated from the campaign's own runs "
               "(classes of equal count of X, bias-corrected), and the input of the largest "
               "Spearman rank correlation |rho| (monotone effects).</p>")
    rows = []
    for i, name in enumerate(c.matrix_rows):
        s1, rho = c.first_order[i], c.spearman[i]
        if len(c.inputs) == 0 or (np.all(np.isnan(s1)) and np.all(np.isnan(rho))):
            continue
        j1 = int(np.nanargmax(s1)) if not np.all(np.isnan(s1)) else None
        j2 = int(np.nanargmax(np.abs(rho))) if not np.all(np.isnan(rho)) else None
        rows.append((name, c.inputs[j1] if j1 is not None else "-", _g(s1[j1]) if j1 is not None else "-",
                     c.inputs[j2] if j2 is not None else "-", f"{rho[j2]:+.2f}" if j2 is not None else "-"))
    out.append(hp.table(["outcome", "largest S1: input", "S1", "largest |rho|: input", "rho"], rows, left_columns=2))
    if c.saltelli:
        out.append("<p>From Saltelli's design (<i>sampling: saltelli</i>): the first-order index S1 and "
                   "the total effect ST (S1 plus every interaction the factor takes part in) of each "
                   "factor, with 95 % bootstrap intervals; a correlated vector is one factor.</p>")
        srows = []
        for i, name in enumerate(c.matrix_rows):
            st = c.saltelli["total"][i]
            if np.all(np.isnan(st)):
                continue
            for j in np.argsort(-np.nan_to_num(st, nan=-1.0))[:3]:
                sl = c.saltelli
                srows.append((name, c.factors[j],
                              f"{sl['first_order'][i, j]:.2f} [{sl['first_order_low'][i, j]:.2f}, "
                              f"{sl['first_order_high'][i, j]:.2f}]",
                              f"{st[j]:.2f} [{sl['total_low'][i, j]:.2f}, {sl['total_high'][i, j]:.2f}]"))
                name = ""
        out.append(hp.table(["outcome", "factor", "S1 [95 %]", "ST [95 %]"], srows, left_columns=2))
    out.append("<h2 id='worst'>Worst runs</h2>"
               f"<p>Failed runs first, then by final position error. Reproduce one alone: "
               f"<code>{hp.esc(command)} --run N</code> (its scenario YAML and full log).</p>")
    e = c.y.get("final_position_error_m", np.full(c.n, np.nan))
    order = sorted(range(c.n), key=lambda i: (bool(c.passed[i]), -(e[i] if np.isfinite(e[i]) else np.inf)))
    worst = []
    for i in order[:10]:
        failed = [t for t, col in zip(c.criteria_text, c.criterion_columns) if not c.ok[col][i]]
        worst.append((int(c.index[i]), c.status[i], c.reason[i], "; ".join(failed), _g(e[i])))
    out.append(hp.table(["run", "status", "reason", "fails", "final position error [m]"], worst, left_columns=4))
    out.append("<h2 id='file'>Campaign file</h2><pre>" + hp.esc(a.get("campaign_yaml", "")) + "</pre>")
    return out


def build(args):
    c = Campaign(args.campaign)
    try:
        os.makedirs(args.out, exist_ok=True)
    except OSError as e:
        raise ReportError(args.out, f"cannot create the output directory ({e.strerror})")
    from .plotting import save_figure  # matplotlib only now
    varying = c.varying_outcomes()
    crit = [k for k in c.criterion_outcomes() if k in varying] or varying[:1]
    pass_inputs = c.ranked_inputs("pass")[:3] if (c.passed.any() and not c.passed.all()) else []
    specs = [
        (Spec(1, "campaign_histograms", "Outcome histograms",
              "Each outcome that varies over the completed runs; criteria bounds dashed red."),
         lambda: fig_histograms(c, varying)),
        (Spec(2, "campaign_cdfs", "Empirical CDFs of the outcomes",
              "The fraction of completed runs at or below each value; where a bound crosses the curve, "
              "the fraction of runs within it."), lambda: fig_cdfs(c, varying)),
        (Spec(3, "campaign_scatter", "Outcomes against their most sensitive inputs",
              "Each criterion's outcome against its three most important inputs (by S1, then |rho|); "
              "red crosses failed a criterion."), lambda: fig_scatter(c, crit)),
        (Spec(4, "campaign_pass_vs_inputs", "Success probability against the most sensitive inputs",
              "P(pass) per class of the input (all runs, failed and refused ones included), with 95 % "
              "Wilson intervals; the dotted line is the campaign's rate. Empty when every run passed "
              "or none did."), lambda: fig_pass_vs_inputs(c, pass_inputs)),
        (Spec(5, "campaign_sensitivity", "Sensitivity matrices",
              "First-order index S1 and Spearman rho of every varying outcome (and pass) against "
              "every dispersed input."), lambda: fig_sensitivity(c, varying + ["pass"])),
    ]
    if c.saltelli:
        specs.append((Spec(6, "campaign_saltelli", "First-order and total-effect indices",
                           "Saltelli's design: each factor's first-order index S1 (its effect alone) and "
                           "total effect ST (with every interaction), with 95 % bootstrap intervals over "
                           "the base samples, for each criterion's outcome and the satellite's drift and "
                           "rotation. ST well above S1 means the factor acts through interactions."),
                      lambda: fig_saltelli(c, crit + [k for k in ("satellite_drift_m", "satellite_rotation_rad")
                                                      if k in varying and k not in crit])))
    figures = []
    for spec, make in specs:
        if spec.number in (1, 2, 5, 6) and not varying:
            continue
        try:
            save_figure(make(), args.out, spec.stem)
        except OSError as e:
            raise ReportError(os.path.join(args.out, spec.stem), f"cannot write ({e.strerror})")
        figures.append(spec)
    folder = os.path.dirname(os.path.abspath(args.campaign))
    command = f"spacehil campaign {c.attrs.get('campaign_file', 'FILE')} --out {folder}"
    created = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    links = [("campaign", "Campaign"), ("success", "Success"), ("outcomes", "Outcomes"),
             ("sensitivity", "Sensitivity"), ("worst", "Worst runs")]
    links += [(f"fig{s.number:02d}", s.title) for s in figures]
    body = [f"<h1>spacehil campaign: {hp.esc(c.attrs.get('campaign_name', ''))}</h1>"
            f"<p>{hp.esc(c.attrs.get('campaign_description', ''))}</p>"
            f"<p>From <code>{hp.esc(args.campaign)}</code>, report written {created}.</p>",
            "<p>" + " | ".join(f"<a href='#{a}'>{hp.esc(t)}</a>" for a, t in links) + "</p>",
            *tables(c, command), "<h2 id='figures'>Figures</h2>",
            *(hp.figure_block(s, args.out) for s in figures)]
    index = os.path.join(args.out, "index.html")
    try:
        with open(index, "w", encoding="utf-8") as f:
            f.write(hp.page(f"spacehil campaign: {c.attrs.get('campaign_name', '')}", "".join(body)))
    except OSError as e:
        raise ReportError(index, f"cannot write ({e.strerror})")
    return index


def main(argv=None):
    p = argparse.ArgumentParser(prog="spacehil report (campaign)")
    p.add_argument("--campaign", required=True, help="DIR/campaign.h5 (spacehil campaign)")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--debug", action="store_true")
    args = p.parse_args(argv)
    try:
        build(args)
    except ReportError as e:
        print(f"spacehil report: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as e:  # a bug in the report, not in the user's files
        print(f"spacehil report: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        if args.debug:
            traceback.print_exc()
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
