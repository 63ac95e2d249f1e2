"""Figures in the spirit of the paper's figures 8-17, each a list of panels for plotting.py."""
from dataclasses import dataclass

import numpy as np

from .plotting import Panel, Series, panel_figure
from .timing import ylim_excluding
from .units import display, display_duration

EULER_LABELS = ("psi_z (about z)", "theta_y (about y)", "phi_x (about x)")
XYZ = ("x", "y", "z")


@dataclass
class FigureSpec:
    number: int
    stem: str
    title: str
    caption: str
    build: object         # Context -> matplotlib Figure


def _joint_panels(t, ylabel, curves, n_joints, ylims=None, notes=None):
    """One panel per joint; curves = [(array N x n, label, role)] in display units."""
    return [Panel(ylabel=ylabel.format(j=j + 1), title=f"joint {j + 1}",
                  series=[Series(t, y[:, j], label, role) for y, label, role in curves],
                  ylim=None if ylims is None else ylims[j],
                  note="" if notes is None else notes[j])
            for j in range(n_joints)]


def _approximations(ctx):
    """(group, label, role) of each approximation in the file; the default spline last."""
    out = [("polynomial", "5th-order polynomial (paper)", "polynomial")]
    if ctx.val.has("/approximation/spline_simulation/theta"):
        cutoff = ctx.val.attrs.get("simulation_cutoff_hz", "")
        floor = f" {float(cutoff):g} Hz" if cutoff not in ("", None) else ""
        out.append(("spline_simulation",
                    f"spline with the simulation's{floor} floor (input of figures 10-13)",
                    "spline_sim"))
    out.append(("spline", "smoothing spline (default; torques, figures 15-17)", "spline"))
    return out


def fig08_joint_angles(ctx):
    v = ctx.val.data
    t = v["/approximation/t"]
    curves = [(display(v["/approximation/theta_measured"], "rad")[0], "measured (HIL log)",
               "measured")]
    curves += [(display(v[f"/approximation/{g}/theta"], "rad")[0], label, role)
               for g, label, role in _approximations(ctx)]
    return panel_figure("Joint angles measured on the test-bed and their approximations",
                        _joint_panels(t, "theta_{j} [deg]", curves, ctx.log.n_joints), ncols=2)


def fig09_approximation_error(ctx):
    v = ctx.val.data
    t = v["/approximation/t"]
    short = {"polynomial": "poly", "spline_simulation": "sim spline", "spline": "spline"}
    curves, maxima = [], []
    for g, label, role in _approximations(ctx):
        err = display(v[f"/approximation/{g}/error"], "rad")[0]
        curves.append((err, f"{label} - measured", role))
        maxima.append((short[g], np.abs(err).max(axis=0)))
    notes = [", ".join(f"|{name}| {m[j]:.3g}" for name, m in maxima) + " deg max"
             for j in range(ctx.log.n_joints)]
    return panel_figure("Approximation error of the joint angles (approximation - measured)",
                        _joint_panels(t, "error {j} [deg]", curves, ctx.log.n_joints,
                                      notes=notes), ncols=2)


def _component_panels(q, unit, series_by_label, labels):
    """One panel per component of a vector quantity; series = [(t, K x c array, label, role)]."""
    name = "position" if unit == "m" else ("attitude" if q == "satellite" else "orientation")
    panels = []
    for c, comp in enumerate(labels):
        series = []
        for t, values, label, role in series_by_label:
            y, shown = display(values, unit)
            series.append(Series(t, y[:, c], label, role))
        panels.append(Panel(ylabel=f"{comp} [{shown}]", title=f"{q} {name} {comp}",
                            series=series))
    return panels


def _interleave(left, right):
    """Row-major grid order that puts `left` in the first column and `right` in the second."""
    return [p for pair in zip(left, right) for p in pair]


def _unwrapped(values):
    # Plots of Euler angles should not jump by 360 deg when an angle crosses +-180 deg.
    return np.unwrap(values, axis=0)


def _pose_figure(ctx, who, r_name, theta_name, desired):
    """desired: (r N x 3, Theta N x 3) at the log's times, or None."""
    v, d = ctx.val.data, ctx.log.data
    t = v["/free_floating/t"]
    pos = [(t, v[f"/free_floating/hil/{r_name}"], "HIL (model plant in the loop)", "hil"),
           (t, v[f"/free_floating/sim/{r_name}"], "open-loop free-floating simulation", "sim")]
    att = [(t, _unwrapped(v[f"/free_floating/hil/{theta_name}"]), pos[0][2], "hil"),
           (t, _unwrapped(v[f"/free_floating/sim/{theta_name}"]), pos[1][2], "sim")]
    if desired is not None:
        pos.append((d["t"], desired[0], "desired", "desired"))
        att.append((d["t"], _unwrapped(desired[1]), "desired", "desired"))
    panels = _interleave(_component_panels(who, "m", pos, XYZ),
                         _component_panels(who, "rad", att, EULER_LABELS))
    turn = "attitude" if who == "satellite" else "orientation"
    return panel_figure(f"{who.capitalize()} position and {turn} in the inertial frame Pi_ine: "
                        "HIL vs simulation", panels, ncols=2)


def _simulations(ctx):
    """(group, label, role) of each open-loop simulation in the file; the default first."""
    out = [("/free_floating", "simulation - HIL", "sim")]
    if ctx.val.has("/free_floating_polynomial/t"):
        out.append(("/free_floating_polynomial",
                    "simulation driven by the paper's polynomial - HIL", "polynomial"))
    return out


def _difference_figure(ctx, who, r_name, theta_name, angle_name):
    """Differences of the default simulation per component, with norm and rotation angle; the
    simulation driven by the paper's polynomial (when present) gets its own bottom row, since
    its differences are often orders of magnitude larger and would flatten the default's."""
    v = ctx.val.data
    (g, label, role), *others = _simulations(ctx)
    t = v[f"{g}/t"]
    pos = _component_panels(who, "m", [(t, v[f"{g}/diff/{r_name}"], label, role)], XYZ)
    att = _component_panels(who, "rad", [(t, v[f"{g}/diff/{theta_name}"], label, role)],
                            EULER_LABELS)
    for g, label, role in [(g, label, role), *others]:
        t = v[f"{g}/t"]
        source = "" if g == "/free_floating" else " (polynomial input)"
        norm = display(np.linalg.norm(v[f"{g}/diff/{r_name}"], axis=1), "m")[0]
        angle = display(v[f"{g}/diff/{angle_name}"], "rad")[0]
        pos.append(Panel("|diff| [mm]", [Series(t, norm, label, role)],
                         title=f"{who} position difference, norm{source}"))
        att.append(Panel("angle [deg]", [Series(t, angle, label, role)],
                         title=f"{who} rotation angle of R_sim^T R_hil{source}"))
    return panel_figure(f"{who.capitalize()} pose difference, simulation - HIL (inertial frame)",
                        _interleave(pos, att), ncols=2)


def fig10_ee_pose(ctx):
    d = ctx.log.data
    return _pose_figure(ctx, "end-effector", "r_ee_ine", "Theta_ee_ine",
                        desired=(d["r_ee_desired_ine"], d["Theta_ee_desired_ine"]))


def fig11_ee_pose_differences(ctx):
    return _difference_figure(ctx, "end-effector", "r_ee_ine", "Theta_ee_ine",
                              "ee_rotation_angle")


def fig12_satellite_pose(ctx):
    return _pose_figure(ctx, "satellite", "r_s_ine", "Theta_s_ine", desired=None)


def fig13_satellite_pose_differences(ctx):
    return _difference_figure(ctx, "satellite", "r_s_ine", "Theta_s_ine", "s_rotation_angle")


def fig14_loop_timing(ctx):
    d, lg = ctx.log.data, ctx.long
    t = d["t"]
    period, _ = display(d["period"], "s")
    # The first row has no previous iteration (period 0): not a loop period.
    period[0] = np.nan
    compute, compute_unit = display_duration(d["compute_time"])
    threshold = display(lg.threshold, "s")[0]
    period_series = [Series(t, period, "loop period", "measured"),
                     Series(t[[0, -1]], [threshold, threshold],
                            f"long-iteration threshold ({threshold:.3g} ms)", "limit")]
    if lg.index.size:
        period_series.append(Series(t[lg.index], period[lg.index],
                                    f"long iterations ({lg.index.size})", "long",
                                    markers_only=True))
    positive = compute[compute > 0]
    # A log scale when rare spikes would otherwise flatten the ordinary iterations to zero.
    wide = positive.size and positive.max() > 100 * np.median(positive)
    compute_series = Series(t, np.where(compute > 0, compute, np.nan),
                            "model plant compute time (steps 2-5)", "model")
    panels = [Panel("period [ms]", period_series, title="time between loop iterations",
                    spans=lg.intervals, span_label="long iteration"),
              Panel(f"compute time [{compute_unit}]", [compute_series],
                    title="evaluation time of the model plant" + (" (log scale)" if wide else ""),
                    spans=lg.intervals, span_label="long iteration",
                    yscale="log" if wide else "linear")]
    return panel_figure("Control loop timing (paper figure 14)", panels, panel_height=2.2)


NOT_MEASURED = "the test-bed reported no torques"


def _torques_measured(ctx):
    # An ideal test-bed reports zeros; drawing them as "measured" would invent a difference.
    return bool(ctx.val.summary.get("torque", {}).get("measured", True))


def _torque_curves(ctx):
    v = ctx.val.data
    curves = [(v["/torque/tau_measured"], "measured (test-bed)", "measured")]
    if not _torques_measured(ctx):
        curves = []
    curves.append((v["/torque/tau_id"], "inverse dynamics (fixed base, gravity)", "model"))
    if ctx.val.has("/torque/tau_id_friction"):
        curves.append((v["/torque/tau_id_friction"], "inverse dynamics + friction model",
                       "friction"))
    return curves


def fig15_joint2_torque(ctx, joint=2):
    v = ctx.val.data
    t = v["/torque/t"]
    j = joint - 1
    pt, pv = ctx.peaks(joint)
    near = v["/torque/peaks/near_long_iteration"][v["/torque/peaks/joint"].astype(int) == joint]
    torque = [Series(t, y[:, j], label, role) for y, label, role in _torque_curves(ctx)]
    torque.append(Series(t, v["/torque/tau_mujoco"][:, j], "MuJoCo mj_inverse (cross-check)",
                         "mujoco"))
    diff = [Series(t, v["/torque/diff"][:, j], "measured - inverse dynamics", "model")]
    if not _torques_measured(ctx):
        diff, verdict = [], NOT_MEASURED
    elif pt.size:
        diff.append(Series(pt, pv, "detected peaks", "peak", True))
        verdict = f"{int(near.sum())} of {pt.size} peaks follow a long iteration"
    else:
        verdict = "no peaks detected"
    common = dict(spans=ctx.long.intervals, span_label="long iteration (figure 14)")
    panels = [Panel(f"tau_{joint} [N m]", torque, title=f"net torque, joint {joint}",
                    events=pt, event_label="detected peaks", **common),
              Panel("difference [N m]", diff, title=verdict, **common,
                    note="" if diff else NOT_MEASURED)]
    return panel_figure(f"Net torque of joint {joint}: peaks vs long loop iterations",
                        panels, panel_height=2.2)


def _clipped_joint_figure(ctx, title, curves):
    """Per-joint panels whose y-limits leave out the detected peaks (paper, figure 16)."""
    t = ctx.val.data["/torque/t"]
    n = ctx.log.n_joints
    ylims, notes = [], []
    for j in range(n):
        count = ctx.peaks(j + 1)[0].size
        if not curves:
            ylims.append(None)
            notes.append(NOT_MEASURED)
            continue
        ylims.append(ylim_excluding([y[:, j] for y, _, _ in curves], ctx.peak_mask(j + 1)))
        excluded = [f"{count} peak{'s' if count != 1 else ''}"] if count else []
        excluded += ["the long iterations"] if ctx.long.intervals else []
        notes.append("y-limits exclude " + " and ".join(excluded) if excluded else "")
    return panel_figure(title, _joint_panels(t, "tau_{j} [N m]", curves, n, ylims, notes),
                        ncols=2)


def fig16_joint_torques(ctx):
    return _clipped_joint_figure(ctx, "Net joint torques: test-bed vs inverse dynamics",
                                 _torque_curves(ctx))


def fig17_torque_differences(ctx):
    v = ctx.val.data
    curves = [(v["/torque/diff"], "measured - inverse dynamics", "model")]
    if not _torques_measured(ctx):
        curves = []
    elif ctx.val.has("/torque/diff_friction"):
        curves.append((v["/torque/diff_friction"], "measured - (inverse dynamics + friction)",
                       "friction"))
    return _clipped_joint_figure(ctx, "Net joint torque differences, measured - model", curves)


FIGURES = [
    FigureSpec(8, "fig08_joint_angles", "Joint angles and their approximations",
               "Measured joint angles (HIL log) with the paper's 5th-order least-squares "
               "polynomial and the smoothing spline used by default. The approximations give "
               "the smooth velocities and accelerations the inverse dynamics needs.",
               fig08_joint_angles),
    FigureSpec(9, "fig09_approximation_error", "Approximation error",
               "Approximation minus measurement per joint. The paper reports up to 3 deg for "
               "its polynomial; an error well above the encoder noise is systematic and "
               "feeds straight into the simulated end-effector pose.",
               fig09_approximation_error),
    FigureSpec(10, "fig10_ee_pose", "End-effector pose in Pi_ine",
               "End-effector position and ZYX orientation in the inertial frame: as computed "
               "in the loop (eq. 12, model plant + measured arm), by the open-loop "
               "free-floating simulation driven by the eq. 4 torques, and the desired pose.",
               fig10_ee_pose),
    FigureSpec(11, "fig11_ee_pose_differences", "End-effector pose differences",
               "Simulation minus HIL, per component, plus the norm of the position "
               "difference and the frame-independent rotation angle between the two "
               "orientations. The paper reports several mm and about 1-2 deg.",
               fig11_ee_pose_differences),
    FigureSpec(12, "fig12_satellite_pose", "Satellite pose in Pi_ine",
               "Satellite CoM position and attitude: integrated in the loop from the "
               "momentum constraint (eq. 7) vs the open-loop simulation of eq. 4.",
               fig12_satellite_pose),
    FigureSpec(13, "fig13_satellite_pose_differences", "Satellite pose differences",
               "Simulation minus HIL for the satellite, with the position-difference norm "
               "and the rotation angle between the two attitudes.",
               fig13_satellite_pose_differences),
    FigureSpec(14, "fig14_loop_timing", "Loop period and compute time",
               "Time between loop iterations and the model plant's compute time. Iterations "
               "longer than 1.5 x the nominal period (or flagged by the loop) are marked and "
               "shaded; these are the paper's 'significantly higher' evaluation times. In a "
               "simulated run they are injected by the fault profile (the model plant itself "
               "computes in microseconds); in the paper they came from the MATLAB/KST "
               "communication and the pseudo-inverse.",
               fig14_loop_timing),
    FigureSpec(15, "fig15_joint2_torque", "Joint 2 torque and peaks",
               "Joint 2 net torque measured vs inverse dynamics (and MuJoCo as a cross-check), "
               "and their difference with the detected peaks. Shaded: long loop iterations "
               "from figure 14; a peak right after a shaded band supports the paper's "
               "explanation (the robot catches up with a stale command).",
               fig15_joint2_torque),
    FigureSpec(16, "fig16_joint_torques", "Net joint torques",
               "Measured vs inverse-dynamics net torque for every joint. As in the paper, "
               "the y-limits leave out the detected peaks so the agreement elsewhere is "
               "readable; each clipped panel says how many peaks it leaves out.",
               fig16_joint_torques),
    FigureSpec(17, "fig17_torque_differences", "Net joint torque differences",
               "Measured minus inverse dynamics per joint, with the friction model when the "
               "validation included it. The paper reports several N m on joints 1-4 and "
               "tenths of N m on joints 5-7 (y-limits exclude peaks as in figure 16).",
               fig17_torque_differences),
]


FIRST_END_EFFECTOR_FIGURE = 18


def end_effector_figures(log, val):
    """Figures 10 and 11 again for each end effector of a system with several (numbers from 18
    on, two per end effector), when both the log and the validation hold every one."""
    names = [n for n in log.end_effectors if n in (val.end_effectors or [])]
    specs = []
    for k, name in enumerate(names):
        g = f"end_effectors/{name}"

        def pose(ctx, name=name, g=g):
            desired = (ctx.log.end_effector(name, "r_ees_desired_ine"),
                       ctx.log.end_effector(name, "Theta_ees_desired_ine"))
            return _pose_figure(ctx, f"end effector {name}", f"{g}/r_ee_ine",
                                f"{g}/Theta_ee_ine", desired)

        def difference(ctx, name=name, g=g):
            return _difference_figure(ctx, f"end effector {name}", f"{g}/r_ee_ine",
                                      f"{g}/Theta_ee_ine", f"{g}/ee_rotation_angle")

        number = FIRST_END_EFFECTOR_FIGURE + 2 * k
        safe = "".join(c if c.isalnum() or c in "_-" else "_" for c in name)
        specs.append(FigureSpec(number, f"fig{number}_ee_{safe}_pose",
                                f"End effector {name}: pose in Pi_ine",
                                f"As figure 10 for end effector {name}: its pose in the loop "
                                "(eq. 12), by the open-loop simulation, and its desired pose.",
                                pose))
        specs.append(FigureSpec(number + 1, f"fig{number + 1}_ee_{safe}_pose_differences",
                                f"End effector {name}: pose differences",
                                f"As figure 11 for end effector {name}: simulation minus HIL.",
                                difference))
    return specs
