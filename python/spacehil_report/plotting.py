"""One helper for every figure: a grid of time-series panels sharing the time axis.

Each paper figure 8-17 is a set of panels (one per joint or per component), each comparing a
few curves over time, sometimes with marked instants (peaks, long iterations) and shaded
intervals. Figures describe *what* to draw as Panel/Series values; only this module draws.
"""
import math
import os
from dataclasses import dataclass, field

import matplotlib

matplotlib.use("Agg")  # no display: the report runs on servers and in CTest
import matplotlib.pyplot as plt  # noqa: E402  (after the backend choice)

plt.rcParams.update({
    "svg.fonttype": "none",   # text stays text in the SVG: searchable and much smaller
    "svg.hashsalt": "spacehil",  # stable ids, so re-running gives the same SVG
    "path.simplify": True,    # 20 000-sample lines: drop sub-pixel vertices in PNG and SVG
    "font.size": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.titlesize": 8,
    "legend.fontsize": 8,
})

# One look per role across all figures, so "measured" is the same curve everywhere.
STYLE = {
    "measured": dict(color="0.15", lw=1.1),
    "hil": dict(color="0.15", lw=1.1),
    "polynomial": dict(color="tab:orange", lw=1.0, ls="--"),
    "spline": dict(color="tab:blue", lw=1.0),
    "spline_sim": dict(color="tab:brown", lw=1.0, ls="-."),
    "sim": dict(color="tab:red", lw=1.0, ls="--"),
    "desired": dict(color="tab:green", lw=1.0, ls=":"),
    "model": dict(color="tab:blue", lw=1.0),
    "mujoco": dict(color="tab:cyan", lw=0.8, ls=":"),
    "friction": dict(color="tab:purple", lw=1.0, ls="--"),
    "limit": dict(color="tab:red", lw=0.8, ls="--"),
    "peak": dict(color="tab:red", marker="v", ls="none", ms=5),
    "long": dict(color="tab:orange", marker="o", ls="none", ms=4, mfc="none"),
    "span": dict(color="tab:orange", alpha=0.25, lw=0),
}


@dataclass
class Series:
    t: object                 # s
    y: object                 # display unit of the panel
    label: str
    role: str                 # key of STYLE
    markers_only: bool = False


@dataclass
class Panel:
    ylabel: str               # with its unit, e.g. "x [mm]"
    series: list
    title: str = ""
    spans: list = field(default_factory=list)   # [(t0, t1)] shaded, e.g. long iterations
    span_label: str = ""
    events: list = field(default_factory=list)  # [t] marked along the top edge
    event_label: str = ""
    ylim: tuple = None
    yscale: str = "linear"
    note: str = ""            # small text in the corner, e.g. "4 peaks clipped"


def panel_figure(title, panels, ncols=1, xlabel="time [s]", panel_height=1.55, width=None):
    """A figure with `panels` in a row-major grid of `ncols` columns and one shared legend."""
    nrows = math.ceil(len(panels) / ncols)
    width = width or (6.8 if ncols == 1 else 10.0)
    labels = _legend_labels(panels)
    legend_cols = _legend_columns(labels, width)
    # Title and legend take a fixed height in inches, whatever the number of panels.
    header = 0.3 + 0.19 * math.ceil(len(labels) / legend_cols)
    height = header + 0.25 + panel_height * nrows
    fig, axes = plt.subplots(nrows, ncols, sharex=True, squeeze=False, figsize=(width, height))
    flat = axes.ravel()
    for ax, panel in zip(flat, panels):
        _draw_panel(ax, panel)
    for ax in flat[len(panels):]:
        ax.set_visible(False)
    for col in range(ncols):
        # The lowest *visible* panel of each column carries the time axis.
        used = [r for r in range(nrows) if r * ncols + col < len(panels)]
        if used:
            ax = axes[used[-1], col]
            ax.xaxis.set_tick_params(labelbottom=True)
            ax.set_xlabel(xlabel)
    legend = _shared_legend(fig, flat[: len(panels)], legend_cols, top=1.0 - 0.32 / height)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.06 / height, va="top")
    top = 1.0 - header / height
    if legend is not None:
        # The panels start right under the legend as actually drawn.
        box = legend.get_window_extent(fig.canvas.get_renderer())
        top = box.y0 / fig.bbox.height
    _fixed_margins(fig, width, height, top, panel_height, ncols)
    return fig


def _fixed_margins(fig, width, height, top, panel_height, ncols):
    """Margins in inches (tick labels, axis labels, panel titles) instead of tight_layout,
    which measures every tick of every shared axis and took most of the report's time."""
    left, right, bottom = 0.8, 0.15, 0.5     # in
    title = 0.3                              # in, a panel title above its axes
    col_gap = 0.85                           # in, the next column's tick and axis labels
    axes_h = panel_height - title - 0.12
    axes_w = (width - left - right - col_gap * (ncols - 1)) / ncols
    fig.subplots_adjust(left=left / width, right=1.0 - right / width, bottom=bottom / height,
                        top=top - title / height, hspace=(title + 0.12) / axes_h,
                        wspace=col_gap / axes_w)


def _legend_labels(panels):
    """The legend entries in drawing order (series, then the shaded span), each once."""
    labels = []
    for p in panels:
        extra = [p.span_label] if p.spans else []
        extra += [p.event_label] if len(p.events) else []
        for label in [s.label for s in p.series] + extra:
            if label and label not in labels:
                labels.append(label)
    return labels


def _legend_columns(labels, width):
    """As many legend columns as fit the figure width (matplotlib fills column by column)."""
    def entry(label):
        # About 0.065 in per character at 8 pt plus the line sample and padding.
        return 0.75 + 0.065 * len(label)

    best = 1
    for ncol in range(2, len(labels) + 1):
        rows = math.ceil(len(labels) / ncol)
        cols = [labels[i:i + rows] for i in range(0, len(labels), rows)]
        if sum(max(entry(x) for x in col) for col in cols) <= width - 0.3:
            best = ncol
    return best


def _draw_panel(ax, panel):
    for s in panel.series:
        style = dict(STYLE[s.role])
        if not s.markers_only:
            style.pop("marker", None)
        ax.plot(s.t, s.y, label=s.label, **style)
    for i, (t0, t1) in enumerate(panel.spans):
        ax.axvspan(t0, t1, label=panel.span_label if i == 0 else None, **STYLE["span"])
    if len(panel.events):
        # At the top edge, whatever the y-range: instants, not values.
        ax.plot(panel.events, [0.97] * len(panel.events), transform=ax.get_xaxis_transform(),
                label=panel.event_label, **STYLE["peak"])
    ax.set_ylabel(panel.ylabel)
    ax.set_yscale(panel.yscale)
    if panel.title:
        ax.set_title(panel.title, loc="left")
    if panel.ylim is not None:
        ax.set_ylim(*panel.ylim)
    if panel.note:
        ax.text(0.99, 0.96, panel.note, transform=ax.transAxes, ha="right", va="top",
                fontsize=7, color="tab:red", bbox=dict(fc="white", ec="none", alpha=0.8, pad=1))


def _shared_legend(fig, axes, ncol, top):
    """One legend for all panels, each label once; None when nothing has a label."""
    handles, labels = [], []
    for ax in axes:
        for h, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(h)
                labels.append(label)
    if not handles:
        return None
    return fig.legend(handles, labels, loc="upper center", ncol=ncol, bbox_to_anchor=(0.5, top),
                      frameon=False, borderaxespad=0.0)


def save_figure(fig, out_dir, stem):
    """Writes stem.png and stem.svg; returns their paths."""
    paths = []
    for ext, kwargs in (("png", {"dpi": 110}), ("svg", {"metadata": {"Date": None}})):
        path = os.path.join(out_dir, f"{stem}.{ext}")
        fig.savefig(path, **kwargs)
        paths.append(path)
    plt.close(fig)
    return paths
