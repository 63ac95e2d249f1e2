"""`python3 -m spacehil_report`: figures 8-17 and index.html from a run log and its validation.

    PYTHONPATH=python /usr/bin/python3 -m spacehil_report --log RUN.h5 \
        --validation RUN.validation.h5 [--frames DIR] --out DIR

Writes DIR/index.html and the figure files; nothing on stdout (`spacehil report`, which runs
this, prints the page's path). Exit codes: 0 report written, 2 bad input (one line on stderr
naming the file and the problem), 1 internal error, 130 interrupted. Progress lines go to
stderr when it is a terminal.
"""
import argparse
import datetime
import glob
import os
import re
import shutil
import sys
import traceback

from . import html_page as hp
from .context import Context
from .data import load_log, load_validation
from .errors import ReportError
from .scenario import disturbances, parse_scenario_yaml

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURE_COUNT = 10  # paper figures 8-17 (figures.FIGURES; checked by the tests); from 18 on,
# two per end effector of a system with several (figures.end_effector_figures)
CAPTURE_STEM = "capture"  # a capture run's figure (capture.py, docs/capture.md)
EMULATION_STEM = "emulation"  # an emulation run's figures (emulation.py, docs/emulation.md)
EMULATION_REFERENCE_STEM = "emulation_reference"  # ... against the pure simulation (validation)
COMPENSATION_STEM = "compensation"


class Progress:
    """Numbered steps on stderr, only for a person watching a terminal."""

    def __init__(self, total, enabled):
        self.total, self.done, self.enabled = total, 0, enabled

    def step(self, message):
        self.done += 1
        if self.enabled:
            print(f"[{self.done}/{self.total}] {message}", file=sys.stderr, flush=True)


def parse_args(argv):
    p = argparse.ArgumentParser(prog="spacehil report",
                                description="figures 8-17 and index.html of a spacehil run")
    p.add_argument("--log", required=True, help="run log RUN.h5 (spacehil run)")
    p.add_argument("--validation", required=True,
                   help="RUN.validation.h5 (spacehil validate, docs/validation_h5.md)")
    p.add_argument("--frames", help="directory with figure-7 frames fig07_*.png (optional)")
    p.add_argument("--compensation",
                   help="compensation.json of an emulation run (spacehil compensation; optional)")
    p.add_argument("--out", required=True, help="output directory (created if missing)")
    p.add_argument("--debug", action="store_true", help="print tracebacks of errors")
    return p.parse_args(argv)


FRAME_NAME = re.compile(r"^fig07_(?P<scene>.*)_t(?P<time>\d+(?:\.\d+)?)\.png$")


def frame_order(path):
    """By scene, then by time as a number (spacehil render: fig07_<scene>_t<time>.png), so
    t = 100 s follows t = 20 s; other names by name."""
    name = os.path.basename(path)
    m = FRAME_NAME.match(name)
    return (m["scene"], float(m["time"]), name) if m else (name, float("inf"), name)


def frame_scene(name):
    """The row a frame goes in: its scene, or "" for names not in render's pattern."""
    m = FRAME_NAME.match(name)
    return m["scene"] if m else ""


def frame_label(name):
    """"testbed, t = 6.6 s" for render's names, the name itself otherwise."""
    m = FRAME_NAME.match(name)
    return f"{m['scene']}, t = {float(m['time']):g} s" if m else name


def find_frames(frames_dir):
    """Sorted fig07_*.png names in frames_dir; None when no directory was given."""
    if frames_dir is None:
        return None
    if not os.path.isdir(frames_dir):
        raise ReportError(frames_dir, "frames directory does not exist")
    paths = sorted(glob.glob(os.path.join(frames_dir, "fig07_*.png")), key=frame_order)
    for path in paths:
        with open(path, "rb") as f:
            if f.read(8) != PNG_SIGNATURE:
                raise ReportError(path, "frame is not a PNG file")
    return paths


def copy_frames(paths, out_dir):
    """Frames are copied beside index.html so its links work wherever the directory goes."""
    names = []
    for path in paths:
        name = os.path.basename(path)
        target = os.path.join(out_dir, name)
        if os.path.abspath(path) != os.path.abspath(target):
            shutil.copyfile(path, target)
        names.append(name)
    return names


def group_rows(names):
    """Frames in rows of one scene each (the paper's figure 7 is one row of four times)."""
    rows = {}
    for name in names:
        rows.setdefault(frame_scene(name), []).append((name, frame_label(name)))
    return list(rows.values())


def make_output_dir(out_dir):
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as e:
        raise ReportError(out_dir, f"cannot create the output directory ({e.strerror})")
    if not os.access(out_dir, os.W_OK):
        raise ReportError(out_dir, "output directory is not writable")


def summary_html(ctx, settings, dist):
    """Every table of the page; built before any figure so a bad summary_json fails early."""
    log, val, n = ctx.log, ctx.val, ctx.log.n_joints
    return [hp.scenario_section(log, settings),
            hp.run_summary_section(log, ctx.long, dist),
            hp.paper_vs_ours_section(ctx),
            hp.verdict_section(val),
            hp.approximation_section(val, n),
            hp.free_floating_section(val),
            hp.torque_section(ctx),
            hp.disturbance_section(val, dist)]


def build(args, progress):
    progress.step(f"reading {args.log}")
    log = load_log(args.log)
    progress.step(f"reading {args.validation}")
    val = load_validation(args.validation, log)
    frame_paths = find_frames(args.frames)
    make_output_dir(args.out)
    # matplotlib only now: a bad input is reported without paying for its import.
    from .figures import FIGURES, end_effector_figures
    from .plotting import save_figure
    specs = FIGURES + end_effector_figures(log, val)
    progress.total += len(specs) - len(FIGURES)
    ctx = Context.make(log, val)
    settings = parse_scenario_yaml(log.attrs.get("scenario_yaml", ""))
    dist = disturbances(settings, log.data["faults"], ctx.long.index.size, ctx.long.nominal,
                        val.summary.get("verdict"))
    tables = summary_html(ctx, settings, dist)
    from . import capture
    cap = capture.read(args.log)
    has_capture = capture.has_capture(cap)
    if has_capture:
        progress.total += 1
        progress.step("capture figure")
        try:
            save_figure(capture.capture_figure(cap, os.path.basename(args.log)), args.out,
                        CAPTURE_STEM)
        except OSError as e:
            raise ReportError(os.path.join(args.out, CAPTURE_STEM), f"cannot write ({e.strerror})")
        tables.append(hp.capture_section(log, args.out, CAPTURE_STEM))
    from . import emulation
    has_emulation = emulation.has_emulation(cap)
    if has_emulation:
        progress.total += 1
        progress.step("emulation figures")
        comp = None
        try:
            if args.compensation:
                try:
                    comp = emulation.read_compensation(args.compensation)
                except (OSError, ValueError) as e:
                    raise ReportError(args.compensation, f"cannot read ({e})")
                save_figure(emulation.compensation_figure(comp), args.out, COMPENSATION_STEM)
            save_figure(emulation.energy_figure([(os.path.basename(args.log), cap)]), args.out,
                        EMULATION_STEM)
            ref = {k.split("/")[-1]: v for k, v in val.data.items() if k.startswith(emulation.REFERENCE + "/")}
            if ref:
                save_figure(emulation.reference_figure([(os.path.basename(args.log), ref)]), args.out,
                            EMULATION_REFERENCE_STEM)
        except OSError as e:
            raise ReportError(args.out, f"cannot write the emulation figures ({e.strerror})")
        tables.append(hp.emulation_section(args.out, EMULATION_STEM, comp, COMPENSATION_STEM,
                                           val.summary.get("emulation_reference"),
                                           EMULATION_REFERENCE_STEM))
    for spec in specs:
        progress.step(f"figure {spec.number}: {spec.stem}")
        try:
            save_figure(spec.build(ctx), args.out, spec.stem)
        except OSError as e:
            raise ReportError(os.path.join(args.out, spec.stem), f"cannot write ({e.strerror})")
    progress.step(f"writing {os.path.join(args.out, 'index.html')}")
    frames = copy_frames(frame_paths, args.out) if frame_paths is not None else None
    created = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    rows = None if frames is None else group_rows(frames)
    body = [hp.header_section(log, val, created), hp.contents(specs, frames, has_capture, has_emulation), *tables,
            "<h2 id='figures'>Figures</h2>", hp.frames_block(rows, args.out),
            *(hp.figure_block(spec, args.out) for spec in specs)]
    index = os.path.join(args.out, "index.html")
    try:
        with open(index, "w", encoding="utf-8") as f:
            f.write(hp.page(f"spacehil report: {log.attrs.get('scenario_name', '')}",
                            "".join(body)))
    except OSError as e:
        raise ReportError(index, f"cannot write ({e.strerror})")
    return index


def main(argv=None):
    args = parse_args(argv)
    progress = Progress(total=3 + FIGURE_COUNT, enabled=sys.stderr.isatty())
    try:
        index = build(args, progress)
    except ReportError as e:
        print(f"spacehil report: {e}", file=sys.stderr)
        if args.debug:
            traceback.print_exc()
        return 2
    except KeyboardInterrupt:
        print("spacehil report: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug in the report, not in the user's files
        print(f"spacehil report: internal error: {type(e).__name__}: {e}"
              + ("" if args.debug else " (--debug prints the traceback)"), file=sys.stderr)
        if args.debug:
            traceback.print_exc()
        return 1
    return 0
