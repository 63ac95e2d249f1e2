"""The single self-contained HTML page: scenario, summaries, paper vs ours, all figures.

PNG figures are embedded as data URIs so index.html alone can be mailed; the PNG/SVG files
beside it are linked for zooming. Every link points to a file this report wrote.
"""
import base64
import html
import os

import numpy as np

from .units import display, fmt

STATUS = {0: "completed", 1: "robot lost", 2: "robot fault", 3: "controller fault",
          4: "interrupted"}

# Acceptance bounds of issue 4 for an ideal test-bed (no noise, no delay): what "the
# differences grew" is measured against.
IDEAL_EE_POSITION = 0.5e-3      # m
IDEAL_EE_ROTATION = np.radians(0.05)
IDEAL_SAT_ROTATION = np.radians(0.05)
IDEAL_TORQUE = 0.5              # N m

# Noise below this is numerical, not measurement noise (a simulated log without noise).
NOISE_FLOOR = 1e-6              # rad

CSS = """
body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1em}
th,td{border:1px solid #bbb;padding:2px 8px;text-align:right;font-size:90%}
th{background:#eee}td.l,th.l{text-align:left}
pre{background:#f6f6f6;padding:.5em;overflow-x:auto;font-size:85%}
figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #ddd}
figcaption{font-size:90%;color:#333}.warn{background:#fdd;border:1px solid #c00;padding:.5em}
.frames{display:flex;gap:.5em;margin-bottom:.5em}.frames figure{margin:0;flex:1 1 200px}
.note{background:#ffd;border:1px solid #cc0;padding:.5em}
"""


def esc(text):
    return html.escape(str(text), quote=True)


def table(headers, rows, left_columns=1):
    """An HTML table; the first `left_columns` columns are text (left-aligned)."""
    def cell(tag, i, value):
        cls = ' class="l"' if i < left_columns else ""
        return f"<{tag}{cls}>{esc(value)}</{tag}>"

    head = "".join(cell("th", i, h) for i, h in enumerate(headers))
    body = "".join("<tr>" + "".join(cell("td", i, v) for i, v in enumerate(r)) + "</tr>"
                   for r in rows)
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def kv_table(rows):
    """A two-column name/value table without a header row."""
    body = "".join(f"<tr><th class='l'>{esc(k)}</th><td class='l'>{esc(v)}</td></tr>"
                   for k, v in rows)
    return f"<table><tbody>{body}</tbody></table>"


def data_uri(path):
    with open(path, "rb") as f:
        return "data:image/png;base64," + base64.b64encode(f.read()).decode("ascii")


def _deg(x):
    return fmt(np.degrees(x))


def _mm(x):
    return fmt(float(x) * 1e3)


# ---------------------------------------------------------------- sections

def header_section(log, val, created):
    warn = ""
    if "fixture" in val.attrs:
        warn = (f'<p class="warn"><b>Development fixture:</b> {esc(val.attrs["fixture"])}. '
                "The validation numbers below are placeholders, not results.</p>")
    incomplete = ""
    if not int(log.attrs.get("complete", 1)):
        incomplete = ('<p class="warn">The log is marked incomplete: its writer did not close '
                      "it, so the run may have ended early.</p>")
    rows = [("log", log.path), ("validation file", val.path),
            ("scenario", log.attrs.get("scenario_name", "")),
            ("log created (UTC)", log.attrs.get("created_utc", "")),
            ("validation created (UTC)", val.attrs.get("created_utc", "")),
            ("report created (UTC)", created),
            ("versions", f"spacehil {log.attrs.get('spacehil_version', '?')}, MuJoCo "
                         f"{log.attrs.get('mujoco_version', '?')}, validate "
                         f"{val.attrs.get('spacehil_version', '?')}")]
    return (f"<h1>spacehil report: {esc(log.attrs.get('scenario_name', ''))}</h1>{warn}"
            f"{incomplete}{kv_table(rows)}")


def scenario_section(log, settings):
    s = settings
    testbed = s.get("testbed", {})
    faults = s.get("faults", {})
    rows = [("description", s.get("description", "")),
            ("robot / test-bed", f"{s.get('robot', '?')} on the {testbed.get('kind', '?')} "
                                 "test-bed"),
            ("duration", f"{s.get('duration_s', '?')} s"),
            ("control period", f"{fmt(float(log.attrs.get('control_period', 0)) * 1e3)} ms"),
            ("fault profile", faults.get("profile", "?")),
            ("seed", s.get("seed", "?"))]
    yaml = esc(log.attrs.get("scenario_yaml", ""))
    return ("<h2 id='scenario'>Scenario</h2>" + kv_table(rows) +
            f"<details><summary>complete scenario (YAML from the log)</summary><pre>{yaml}"
            "</pre></details>")


def run_summary_section(log, long_iter, dist):
    a = log.attrs
    period = log.data["period"][1:]
    status = int(a.get("summary_status", 0))
    rows = [("status", STATUS.get(status, str(status))),
            ("cycles", str(int(a.get("summary_cycles", len(period))))),
            ("final position error", f"{_mm(a.get('summary_final_position_error', 0))} mm"),
            ("final orientation error",
             f"{_deg(a.get('summary_final_orientation_error', 0))} deg"),
            ("satellite drift", f"{_mm(a.get('summary_satellite_drift', 0))} mm"),
            ("satellite rotation", f"{_deg(a.get('summary_satellite_rotation', 0))} deg"),
            ("loop period median / max",
             f"{fmt(np.median(period) * 1e3)} / {fmt(period.max() * 1e3)} ms"),
            ("long iterations (> 1.5 x period)", str(long_iter.index.size)),
            ("compute time p50 / p99 / max",
             " / ".join(fmt(a.get(f"summary_compute_{k}", 0) * 1e6) for k in ("p50", "p99", "max"))
             + " us"),
            ("deadline misses", str(int(a.get("summary_deadline_misses", 0)))),
            ("delayed / dropped commands", f"{dist.delayed} / {dist.dropped}")]
    return "<h2 id='run'>Run summary</h2>" + kv_table(rows)


def _max_over(values, joints):
    picked = [values[j] for j in joints if j < len(values)]
    return max(picked) if picked else float("nan")


def paper_vs_ours_section(ctx):
    val, log, long_iter = ctx.val, ctx.log, ctx.long
    sv = val.summary_value
    n = log.n_joints
    poly = sv("approximation", "polynomial", "max_abs_rad")
    spline = sv("approximation", "spline", "max_abs_rad")
    tmax, trms = sv("torque", "diff", "max_abs_Nm"), sv("torque", "diff", "rms_Nm")
    tclip = ctx.max_outside_peaks("/torque/diff")
    peaks = sv("torque", "peaks")
    period = log.data["period"][1:]
    ee_euler = sv("free_floating", "Theta_ee_ine", "max_abs")
    r_s = sv("free_floating", "r_s_ine", "max_abs")
    step = np.median(np.diff(val.data["/free_floating/t"]))

    measured = torques_measured(val)
    poly_sim = _polynomial_simulation(val)

    def torque_row(label, joints, paper):
        if not measured:
            return (label, paper, "no torques measured (ideal test-bed)", "17")
        return (label, paper, f"max {fmt(_max_over(tclip, joints))} N m outside the peaks "
                f"(with them {fmt(_max_over(tmax, joints))} N m), RMS up to "
                f"{fmt(_max_over(trms, joints))} N m", "17")

    def with_polynomial(text, index, show):
        # The paper drove its simulation with the polynomial: that is the like-for-like number.
        return text if poly_sim is None else f"{text}; driven by the polynomial: " \
            f"{show(poly_sim[index])}"

    rows = [
        ("end-effector position difference", "several mm",
         with_polynomial(f"max |diff| {_mm(sv('verdict', 'ee_position_max_m'))} mm", 0,
                         lambda x: f"{_mm(x)} mm"), "11"),
        ("end-effector orientation difference", "about 1-2 deg",
         with_polynomial(f"rotation angle max {_deg(sv('verdict', 'ee_rotation_max_rad'))} deg "
                         f"(Euler components up to {_deg(max(ee_euler))} deg)", 1,
                         lambda x: f"{_deg(x)} deg"), "11"),
        ("satellite position / attitude difference", "shown, no number given",
         f"{_mm(max(r_s))} mm / {_deg(sv('verdict', 'sat_rotation_max_rad'))} deg", "13"),
        ("polynomial approximation error", "up to 3 deg",
         f"up to {_deg(max(poly))} deg (smoothing spline: {_deg(max(spline))} deg)", "9"),
        torque_row("torque difference, joints 1-4", range(0, min(4, n)), "several N m"),
        torque_row("torque difference, joints 5-7", range(4, n), "tenths of N m"),
        ("loop period", "about 0.025 s (40 Hz), with spikes",
         f"median {fmt(np.median(period) * 1e3)} ms ({fmt(1.0 / np.mean(period))} Hz mean "
         f"rate), max {fmt(period.max() * 1e3)} ms", "14"),
        ("long iterations", "several, 'significantly higher'",
         f"{long_iter.index.size} above {fmt(long_iter.threshold * 1e3)} ms", "14"),
        ("torque peaks at long iterations", "yes, at the same time stamps",
         f"{peaks.get('near_long_iteration', 0)} of {peaks.get('count', 0)} detected peaks "
         "follow a long iteration" if measured else "no torques measured (ideal test-bed)",
         "15"),
        ("validation simulation", "SimMechanics, Bogacki-Shampine, 0.005 s",
         f"MuJoCo, Bogacki-Shampine, {fmt(step)} s", "10-13"),
    ]
    return ("<h2 id='paper'>Paper reported vs ours</h2>" +
            table(["quantity", "paper (section 5)", "ours (this run)", "figure"], rows,
                  left_columns=3))


def torques_measured(val):
    """False when the robot reported only zeros (ideal test-bed): no torque comparison."""
    return bool(val.summary.get("torque", {}).get("measured", True))


def verdict_section(val):
    sv = val.summary_value
    rows = [("end-effector position, max |diff|", f"{_mm(sv('verdict', 'ee_position_max_m'))} mm"),
            ("end-effector rotation, max angle",
             f"{_deg(sv('verdict', 'ee_rotation_max_rad'))} deg"),
            ("satellite rotation, max angle", f"{_deg(sv('verdict', 'sat_rotation_max_rad'))} deg")]
    notes = sv("verdict", "notes")
    items = "".join(f"<li>{esc(n)}</li>" for n in notes) if isinstance(notes, list) else ""
    return ("<h2 id='validation'>Validation summary</h2>" + kv_table(rows) +
            (f"<ul>{items}</ul>" if items else ""))


APPROXIMATION_NAMES = {"polynomial": "polynomial", "spline": "spline",
                       "spline_simulation": "simulation spline"}


def approximation_section(val, n):
    sv = val.summary_value
    groups = ["polynomial", "spline"]
    if "spline_simulation" in val.summary.get("approximation", {}):
        groups.append("spline_simulation")
    cols, headers = [], [""]
    for g in groups:
        for k, what in (("max_abs_rad", "max"), ("rms_rad", "RMS")):
            cols.append(sv("approximation", g, k))
            headers.append(f"{APPROXIMATION_NAMES[g]} {what} [deg]")
    sigma = sv("approximation", "noise_sigma_rad")
    lam = val.data["/approximation/spline/lambda"]
    rows = [[f"joint {j + 1}"] + [_deg(c[j]) for c in cols] + [_deg(sigma[j]), fmt(lam[j])]
            for j in range(n)]
    headers += ["noise sigma [deg]", "spline lambda [s^3]"]
    settings = ""
    if "spline_simulation" in groups:
        settings = (f"<p>The free-floating simulation (figures 10-13) is driven by the spline "
                    f"with a smoothing floor of {_cutoff(val)} Hz tied to its 5 ms step "
                    f"(end padding: "
                    f"{esc(val.attrs.get('spline_pad_mode', '?'))}); the torque analysis "
                    "(figures 15-17) uses the default spline.</p>")
    return ("<h3>Approximation of the measured joint angles (figures 8-9)</h3>" +
            table(headers, rows) + settings + spline_explanation(val))


def _cutoff(val):
    try:
        return f"{float(val.attrs.get('simulation_cutoff_hz')):g}"
    except (TypeError, ValueError):
        return esc(val.attrs.get("simulation_cutoff_hz", "?"))


def _polynomial_simulation(val):
    """(position max m, rotation max rad) of the simulation driven by the polynomial, or None."""
    p = val.summary.get("free_floating_polynomial")
    if not isinstance(p, dict) or "ee_position_max_m" not in p:
        return None
    return p["ee_position_max_m"], p.get("ee_rotation_angle_max_rad", float("nan"))


def spline_explanation(val):
    """Why the smoothing spline is the default, with this run's numbers."""
    sv = val.summary_value
    p_max, p_rms = sv("approximation", "polynomial", "max_abs_rad"), sv(
        "approximation", "polynomial", "rms_rad")
    s_max, s_rms = sv("approximation", "spline", "max_abs_rad"), sv(
        "approximation", "spline", "rms_rad")
    sigma = float(np.max(sv("approximation", "noise_sigma_rad")))
    jp = int(np.argmax(p_max))
    p_rms_worst, s_rms_worst = max(p_rms), max(s_rms)
    if sigma < NOISE_FLOOR:
        noise = ("The log carries no measurable noise (estimated sigma below "
                 f"{_deg(NOISE_FLOOR)} deg), so the spline follows the samples almost exactly.")
    else:
        noise = (f"The spline's RMS error is {fmt(s_rms_worst / sigma)} times the estimated "
                 f"noise sigma of {_deg(sigma)} deg (the polynomial's: "
                 f"{fmt(p_rms_worst / sigma)} times): the spline removes the noise, the "
                 "polynomial also removes part of the motion.")
    if s_rms_worst < p_rms_worst and max(s_max) < max(p_max):
        verdict = (f"<p><b>Why the smoothing spline is the default.</b> The paper's single "
                   f"5th-order polynomial per joint has six coefficients for the whole run. "
                   f"The joints move fast in the first seconds and hardly afterwards, a shape "
                   f"such a polynomial cannot follow: its error reaches {_deg(p_max[jp])} deg "
                   f"(joint {jp + 1}) with an RMS of up to {_deg(p_rms_worst)} deg, against "
                   f"{_deg(max(s_max))} deg and {_deg(s_rms_worst)} deg for the spline "
                   f"({_how_much_smaller(p_rms_worst, s_rms_worst)} RMS). "
                   f"{noise} The spline's smoothing is chosen from the noise, so its first and "
                   "second derivatives stay smooth enough for the inverse dynamics (eq. 4), "
                   "while the polynomial's systematic error reappears in the open-loop "
                   "simulation as pose differences (the paper's several mm and 1-2 deg)."
                   f"{_simulation_comparison(val)}{_kink_caveat(val)}</p>")
    else:
        verdict = (f"<p><b>Spline vs polynomial.</b> In this run the smoothing spline is not "
                   f"better than the 5th-order polynomial (max {_deg(max(s_max))} vs "
                   f"{_deg(max(p_max))} deg, RMS {_deg(s_rms_worst)} vs {_deg(p_rms_worst)} "
                   f"deg). {noise}</p>")
    return verdict


def _how_much_smaller(big, small):
    ratio = big / max(small, 1e-300)
    if ratio >= 1e3:
        return f"about {int(np.log10(ratio))} orders of magnitude smaller"
    return f"{fmt(ratio, 2)} times smaller"


def _kink_caveat(val):
    """A spline that follows the data also follows its kinks: say so when they showed."""
    near = val.summary.get("torque", {}).get("peaks", {}).get("near_long_iteration", 0)
    if not near or not torques_measured(val):
        return ""
    return (" Following the data has a price where the data has a kink: after a long loop "
            "iteration the joints change speed abruptly, the spline's second derivative peaks "
            f"there, and so do the inverse-dynamics torques ({near} of the torque peaks follow "
            "a long iteration, figure 15), the effect the paper saw with numerical derivatives.")


def _simulation_comparison(val):
    poly = _polynomial_simulation(val)
    if poly is None:
        return ""
    sv = val.summary_value
    return (f" Driven by the polynomial, the open-loop simulation leaves the HIL end-effector "
            f"by up to {_mm(poly[0])} mm and {_deg(poly[1])} deg; driven by the spline by "
            f"{_mm(sv('verdict', 'ee_position_max_m'))} mm and "
            f"{_deg(sv('verdict', 'ee_rotation_max_rad'))} deg (figure 11).")


def free_floating_section(val):
    labels = {"r_ee_ine": ("end-effector position", "xyz"),
              "Theta_ee_ine": ("end-effector orientation (ZYX)", ("psi_z", "theta_y", "phi_x")),
              "r_s_ine": ("satellite position", "xyz"),
              "Theta_s_ine": ("satellite attitude (ZYX)", ("psi_z", "theta_y", "phi_x")),
              "theta": ("joint angles", [str(j + 1) for j in range(7)])}
    rows = []
    for q, (name, comps) in labels.items():
        entry = val.summary_value("free_floating", q)
        unit = entry.get("unit", "m" if q.startswith("r_") else "rad")
        mx, _ = display(entry["max_abs"], unit)
        rms, shown = display(entry["rms"], unit)
        for c in range(len(mx)):
            comp = comps[c] if c < len(comps) else str(c + 1)
            rows.append((f"{name} {comp}", shown, fmt(mx[c]), fmt(rms[c])))
    for name, entry in val.summary.get("free_floating", {}).get("end_effectors", {}).items():
        for q, (what, comps) in list(labels.items())[:2]:
            mx, _ = display(entry[q]["max_abs"], entry[q]["unit"])
            rms, shown = display(entry[q]["rms"], entry[q]["unit"])
            what = what.replace("end-effector", f"end effector {name}:")
            rows += [(f"{what} {comps[c]}", shown, fmt(mx[c]), fmt(rms[c])) for c in range(3)]
    return ("<h3>Open-loop free-floating simulation vs HIL (figures 10-13, and from 18 on "
            "per end effector)</h3>" +
            table(["quantity", "unit", "max |sim - HIL|", "RMS"], rows, left_columns=2))


def torque_section(ctx):
    val, n = ctx.val, ctx.log.n_joints
    sv = val.summary_value
    diff = sv("torque", "diff")
    fric = val.summary.get("torque", {}).get("diff_friction")
    mj = sv("torque", "mujoco_vs_id_max_abs_Nm")
    clipped = ctx.max_outside_peaks("/torque/diff")
    headers = ["", "max |diff| [N m]", "max outside peaks [N m]", "RMS [N m]"]
    if fric:
        headers += ["with friction: max outside peaks [N m]", "with friction: RMS [N m]"]
        fric_clipped = ctx.max_outside_peaks("/torque/diff_friction")
    headers.append("MuJoCo vs ours, max [N m]")
    rows = []
    for j in range(n):
        row = [f"joint {j + 1}", fmt(diff["max_abs_Nm"][j]), fmt(clipped[j]),
               fmt(diff["rms_Nm"][j])]
        if fric:
            row += [fmt(fric_clipped[j]), fmt(fric["rms_Nm"][j])]
        rows.append(row + [fmt(mj[j])])
    peaks = sv("torque", "peaks")
    if not torques_measured(val):
        return ("<h3>Fixed-base joint torques (figures 15-17)</h3><p class='note'>The robot "
                "reported no joint torques (an ideal test-bed has no dynamics): the torque "
                "comparison does not apply to this run; figures 15-17 show the model torques "
                "only.</p>")
    text = (f"<p>Torque peaks detected: {peaks.get('count', 0)}, of which "
            f"{peaks.get('near_long_iteration', 0)} follow a long loop iteration "
            f"({peaks.get('long_iterations', 0)} long iterations counted by the validation). "
            "'Outside peaks' leaves out the same windows as the y-limits of figures 16-17: "
            "around each peak of the joint and around each long iteration.</p>")
    return ("<h3>Fixed-base joint torques, measured - inverse dynamics (figures 15-17)</h3>" +
            table(headers, rows) + text)


def disturbance_section(val, dist):
    """When delay or noise were present: say that the differences grew, by how much, and why."""
    sv = val.summary_value
    ee_pos, ee_rot = sv("verdict", "ee_position_max_m"), sv("verdict", "ee_rotation_max_rad")
    sat_rot = sv("verdict", "sat_rotation_max_rad")
    torque = max(sv("torque", "diff", "rms_Nm"))
    ratios = [(ee_pos / IDEAL_EE_POSITION, f"end-effector position {_mm(ee_pos)} mm", "0.5 mm"),
              (ee_rot / IDEAL_EE_ROTATION, f"end-effector rotation {_deg(ee_rot)} deg",
               "0.05 deg"),
              (sat_rot / IDEAL_SAT_ROTATION, f"satellite rotation {_deg(sat_rot)} deg",
               "0.05 deg")]
    grew = [f"{what} ({fmt(r, 2)} times the ideal test-bed's {bound})"
            for r, what, bound in ratios if r > 1.0]
    if not dist.any:
        source = ("the model plant and the validation itself" if dist.testbed_kind == "ideal"
                  else "the model plant, the test-bed's servo dynamics and the validation")
        bounds = ("They are within the bounds an ideal test-bed meets (0.5 mm, 0.05 deg)."
                  if not grew else f"Beyond the ideal test-bed's bounds: {'; '.join(grew)}.")
        return ("<h2 id='disturbances'>Injected delay and noise</h2><p>None: no command was "
                "delayed or dropped, no loop iteration was long and the test-bed added no "
                f"noise, so the differences above come from {source}. {esc(bounds)}</p>")
    reasons = []
    if dist.delayed or dist.dropped or dist.long_iterations:
        reasons.append("Late, lost or stale commands make the robot run on an old velocity and "
                       "then catch up quickly: the measured joint path the loop integrated "
                       "(eq. 7, one step per sample) has corners and fast segments that the "
                       "smooth approximation driving the open-loop simulation rounds off; "
                       "because the satellite's attitude depends on the path (the system is "
                       "nonholonomic), the two integrations part and the difference persists. The "
                       "same catch-up gives large joint accelerations, hence the torque peaks "
                       "after long iterations (figure 15).")
    if dist.encoder_noise > 0:
        reasons.append("Encoder noise enters the loop's numerical joint velocities (step 2) "
                       "and therefore the integrated satellite motion, while the validation "
                       "works from an approximation that removes the noise; the approximation "
                       "error (figure 9) can no longer be zero.")
    if dist.torque_noise > 0:
        reasons.append(f"Torque-sensor noise adds directly to the measured-minus-model "
                       f"torques (its sigma of {fmt(dist.torque_noise)} N m against an RMS "
                       f"difference of up to {fmt(torque)} N m here).")
    if grew:
        head = (f"<p><b>The differences grew.</b> With these disturbances the open-loop "
                f"simulation differs from the HIL log by up to {'; '.join(grew)}. The bounds "
                f"are those an ideal test-bed (no noise, no delay) meets in issue 4's "
                f"acceptance test.</p>")
    else:
        head = ("<p><b>The differences did not grow measurably:</b> they stay within the "
                "ideal-test-bed bounds (0.5 mm, 0.05 deg end-effector, 0.05 deg satellite "
                "attitude) despite the disturbances, which were too small to show.</p>")
    items = "".join(f"<li>{esc(i)}</li>" for i in dist.items)
    why = "".join(f"<p>{esc(r)}</p>" for r in reasons)
    return (f"<h2 id='disturbances'>Injected delay and noise</h2><p>This run had:</p>"
            f"<ul>{items}</ul>{head}{why}")


def figure_block(spec, out_dir):
    png, svg = f"{spec.stem}.png", f"{spec.stem}.svg"
    uri = data_uri(os.path.join(out_dir, png))
    return (f"<figure id='fig{spec.number:02d}'><img src='{uri}' alt='{esc(spec.title)}'>"
            f"<figcaption><b>Figure {spec.number}: {esc(spec.title)}.</b> {esc(spec.caption)} "
            f"<a href='{esc(svg)}'>SVG</a> | <a href='{esc(png)}'>PNG</a></figcaption></figure>")


def frames_block(rows, out_dir):
    """Figure 7: the rendered frames (copied next to the page); rows = [[(file, label)]]."""
    if rows is None:
        return ""
    if not rows:
        return ("<h3 id='fig07'>Figure 7: frames of the run</h3><p class='note'>No "
                "fig07_*.png frames were found in the frames directory.</p>")

    def frame(name, label):
        return (f"<figure><img src='{data_uri(os.path.join(out_dir, name))}' alt='{esc(label)}'>"
                f"<figcaption><a href='{esc(name)}'>{esc(label)}</a></figcaption></figure>")

    items = "".join("<div class='frames'>" + "".join(frame(*f) for f in row) + "</div>"
                    for row in rows)
    return ("<h3 id='fig07'>Figure 7: frames of the virtual test-bed</h3>"
            "<p>Rendered offscreen from the log, one row per scene, in the spirit of the "
            "paper's camera frames at t = 0, 6.6, 13.3 and 20 s.</p>" + items)


CAPTURE_PHASES = ["off", "approach", "synchronise", "final approach", "grasp", "detumble",
                  "done", "retreat", "aborted"]
CAPTURE_ABORTS = ["none", "timeout before the grasp", "lost tracking of the fixture",
                  "velocity or joint limits engaged too long", "the model plant rejected the grasp"]


def _name(names, value):
    i = int(value)
    return names[i] if 0 <= i < len(names) else str(i)


def capture_section(log, out_dir, stem):
    """The capture's outcomes (run summary attributes) and its figure (capture.capture_figure)."""
    a = log.attrs

    def g(key):
        return float(a.get(f"summary_capture_{key}", float("nan")))

    rows = [("success", "yes" if g("success") == 1 else "no"),
            ("final phase", _name(CAPTURE_PHASES, g("final_phase"))),
            ("abort reason", _name(CAPTURE_ABORTS, g("abort_reason"))),
            ("time to grasp / to done", f"{fmt(g('time_to_grasp'))} / {fmt(g('time_to_done'))} s"),
            ("tracking error once synchronised: max / RMS",
             f"{_mm(g('max_tracking_error'))} / {_mm(g('rms_tracking_error'))} mm"),
            ("momentum change across the grasp (relative)", fmt(g("momentum_change"))),
            ("kinetic energy before / after the grasp",
             f"{fmt(g('energy_before'))} / {fmt(g('energy_after'))} J"),
            ("residual rate relative to the servicer / of the stack",
             f"{_deg(g('residual_relative_rate'))} / {_deg(g('residual_stack_rate'))} deg/s"),
            ("servicer attitude excursion", f"{_deg(g('attitude_excursion'))} deg")]
    if "summary_capture_detumble_torque_ratio" in a:
        rows.append(("peak detumbling torque / joint torque limit", fmt(g("detumble_torque_ratio"))))
    png, svg = f"{stem}.png", f"{stem}.svg"
    fig = (f"<figure id='capture_figure'><img src='{data_uri(os.path.join(out_dir, png))}' "
           f"alt='capture'><figcaption><b>Capture.</b> The fixture relative to the end effector "
           f"(log scale), the phase timeline, servicer + target momentum relative to its start "
           f"and the kinetic energy across the grasp (dashed line), the target's rate relative "
           f"to the servicer (detumbling) and the servicer's attitude excursion. "
           f"<a href='{esc(svg)}'>SVG</a> | <a href='{esc(png)}'>PNG</a></figcaption></figure>")
    return "<h2 id='capture'>Capture of the target</h2>" + kv_table(rows) + fig


def _figure(out_dir, stem, anchor, caption):
    png, svg = f"{stem}.png", f"{stem}.svg"
    return (f"<figure id='{anchor}'><img src='{data_uri(os.path.join(out_dir, png))}' "
            f"alt='{esc(stem)}'><figcaption>{caption} "
            f"<a href='{esc(svg)}'>SVG</a> | <a href='{esc(png)}'>PNG</a></figcaption></figure>")


def emulation_section(out_dir, energy_stem, comp, comp_stem, reference=None, reference_stem=None):
    """A microgravity-emulation run (docs/emulation.md): against the pure simulation in
    microgravity (reference: the validation summary's emulation_reference, or None), the
    gravity compensation's residual per joint and model (comp: compensation.json, or None) and
    the energy balance of the port."""
    body = "<h2 id='emulation'>Microgravity emulation</h2>"
    if reference is not None:
        rows = [("emulated end effector - pure simulation, max / at the end",
                 f"{fmt(reference['ee_distance_max_m'] * 1e3)} / "
                 f"{fmt(reference['ee_distance_final_m'] * 1e3)} mm"),
                ("joint angles, max", f"{fmt(np.degrees(reference['joint_error_max_rad']))} deg"),
                ("kinetic energy at the end, emulated / pure",
                 f"{fmt(reference['kinetic_energy_final_emulated_J'])} / "
                 f"{fmt(reference['kinetic_energy_final_pure_J'])} J")]
        if reference["mockup"]:
            rows.append(("pure contact: peak normal force, penetration",
                         f"{fmt(reference['peak_normal_force_pure_N'])} N, "
                         f"{fmt(reference['penetration_max_pure_m'] * 1e3)} mm"))
        body += kv_table(rows) + _figure(
            out_dir, reference_stem, "emulation_reference_figure",
            "<b>Emulation against microgravity.</b> The same system simulated in microgravity "
            "(one MuJoCo model with the same contact, no robot, no loop): the emulated end "
            "effector's distance from it, both kinetic energies, the pure contact force.")
    if comp is not None:
        rows = []
        for m in comp["models"]:
            for phase, name in (("rest", "at rest"), ("motion", "in motion")):
                s = m[phase]
                if s["samples"]:
                    rows.append((f"{m['label']}, {name} ({s['samples']} samples): RMS / max over joints",
                                 f"{fmt(max(s['rms']))} / {fmt(max(s['max_abs']))} N m"))
        if comp.get("torque_noise_std", 0) > 0:
            rows.append(("torque sensor noise (scenario)", f"{fmt(comp['torque_noise_std'])} N m"))
        body += kv_table(rows) + _figure(
            out_dir, comp_stem, "compensation_figure",
            f"<b>Gravity compensation quality.</b> The external torque estimate "
            f"({esc(comp['compensation'])} compensation) recomputed from the measured joints and "
            f"torques with each model of the ground arm, per joint, at rest (fastest joint below "
            f"{fmt(comp['rest_speed'])} rad/s) and in motion; with nothing touching the arm it is "
            f"the compensation's residual. Right: the model in use over time.")
    body += _figure(out_dir, energy_stem, "emulation_figure",
                    "<b>Emulation.</b> The external torque estimate per joint and the energy "
                    "balance of the emulated port (work by the environment, work into the "
                    "emulated arm, the passivity observer).")
    return body


def contents(specs, frames, capture=False, emulation=False):
    links = [("scenario", "Scenario"), ("run", "Run summary"), ("paper", "Paper vs ours"),
             ("validation", "Validation summary"), ("disturbances", "Delay and noise")]
    if capture:
        links.append(("capture", "Capture"))
    if emulation:
        links.append(("emulation", "Emulation"))
    if frames is not None:
        links.append(("fig07", "Figure 7"))
    links += [(f"fig{s.number:02d}", f"Figure {s.number}") for s in specs]
    return "<p>" + " | ".join(f"<a href='#{a}'>{esc(t)}</a>" for a, t in links) + "</p>"


def page(title, body):
    return (f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>{esc(title)}</title><style>{CSS}</style></head><body>{body}</body></html>\n")
