"""Tests of the report (python/spacehil_report), run by CTest with Debian's /usr/bin/python3.

One short real run (spacehil run, 3 s at the paper's 25 ms loop with long iterations and
encoder noise) is made once; its validation file is made by `spacehil validate` when the
binary has that command, by the development fixture generator otherwise. Environment:
SPACEHIL_CLI = the spacehil binary, PYTHONPATH = python/ (both set by tests/CMakeLists.txt).
"""
import html.parser
import json
import math
import os
import pty
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402

from spacehil_report import html_page as hp  # noqa: E402
from spacehil_report.context import Context  # noqa: E402
from spacehil_report.data import load_log, load_validation  # noqa: E402
from spacehil_report.devtools.fake_validation import generate  # noqa: E402
from spacehil_report.figures import FIGURES  # noqa: E402
from spacehil_report.report import FIGURE_COUNT, summary_html  # noqa: E402
from spacehil_report.scenario import disturbances, parse_scenario_yaml  # noqa: E402
from spacehil_report.timing import long_iterations, ylim_excluding  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
PYTHON = os.environ.get("SPACEHIL_PYTHON", "/usr/bin/python3")

# The paper's loop (25 ms) with long iterations and a little encoder noise: disturbances the
# report must name, in a run short enough for a unit test.
SCENARIO = """\
name: report_test
description: short paper-like run for the report tests
robot: iiwa14
initial:
  theta_deg: [-26.25, 65.96, 0.72, 67.57, -63.15, -2.56, 140.79]
desired:
  r_ee_m: [0.948, -0.225, 0.094]
  Theta_ee_deg: [-88.38, -37.27, -56.99]
plant:
  derivative_cutoff_hz: 0
testbed:
  kind: mujoco
  physics_step_s: 0.0005
  encoder_noise_std_deg: 0.001
faults:
  profile: paper
  long_iteration_probability: 0.05
duration_s: 3
control_period_s: 0.025
seed: 3
"""

FRAMES = ["fig07_testbed_t00.0.png", "fig07_testbed_t20.0.png", "fig07_testbed_t100.0.png",
          "fig07_satellite_t06.6.png"]

# Units each figure must show on its axes (degrees and mm at the edge, labelled).
FIGURE_UNITS = {8: ["[deg]"], 9: ["[deg]"], 10: ["[mm]", "[deg]"], 11: ["[mm]", "[deg]"],
                12: ["[mm]", "[deg]"], 13: ["[mm]", "[deg]"], 14: ["[ms]"], 15: ["[N m]"],
                16: ["[N m]"], 17: ["[N m]"]}


def spacehil_cli():
    path = os.environ.get("SPACEHIL_CLI") or os.path.join(REPO, "build", "apps", "spacehil")
    if not os.access(path, os.X_OK):
        raise RuntimeError(f"spacehil binary not found at {path}: set SPACEHIL_CLI")
    return path


def has_validate_command():
    """Until `spacehil validate` exists, the validation file comes from the fixture generator."""
    r = subprocess.run([spacehil_cli(), "--help"], capture_output=True, text=True, timeout=30)
    return any(line.split()[:1] == ["validate"] for line in r.stdout.splitlines())


def run_report(*args):
    env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"), PYTHONDONTWRITEBYTECODE="1")
    return subprocess.run([PYTHON, "-m", "spacehil_report", *args], capture_output=True,
                          text=True, env=env, timeout=120)


def assert_png_has_data(testcase, path, min_size=(300, 500)):
    """A decodable PNG, big enough, not blank: varied pixels and some ink on the page."""
    img = mpimg.imread(path)
    testcase.assertGreaterEqual(img.shape[0], min_size[0], path)
    testcase.assertGreaterEqual(img.shape[1], min_size[1], path)
    rgb = img[..., :3].astype(float)
    testcase.assertGreater(rgb.var(), 1e-3, f"{path}: blank image (no pixel variance)")
    ink = np.mean(rgb.min(axis=2) < 0.9)
    testcase.assertGreater(ink, 0.01, f"{path}: almost nothing drawn ({ink:.3%} non-white)")
    testcase.assertLess(ink, 0.9, f"{path}: almost all dark ({ink:.3%} non-white)")


class Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids, self.tags = [], set(), []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for name, value in attrs:
            if name in ("href", "src"):
                self.refs.append(value)
            if name == "id":
                self.ids.add(value)


class Fixture:
    """The shared run: log, fixture validation, frames directory and one good report."""
    tmp = log = val = frames = out = result = None
    real_validation = False


def run_scenario(scenario, out_dir):
    """`spacehil run SCENARIO --out OUT_DIR`; raises when it fails."""
    run = subprocess.run([spacehil_cli(), "run", scenario, "--out", out_dir, "--quiet"],
                         capture_output=True, text=True, timeout=120)
    if run.returncode != 0:
        raise RuntimeError(f"spacehil run failed ({run.returncode}): {run.stderr}")


def setUpModule():
    Fixture.tmp = tempfile.mkdtemp(prefix="spacehil_report_test_")
    scenario = os.path.join(Fixture.tmp, "report_test.yaml")
    with open(scenario, "w") as f:
        f.write(SCENARIO)
    run_scenario(scenario, Fixture.tmp)
    Fixture.log = os.path.join(Fixture.tmp, "report_test.h5")
    Fixture.val = os.path.join(Fixture.tmp, "report_test.validation.h5")
    Fixture.real_validation = has_validate_command()
    if Fixture.real_validation:
        v = subprocess.run([spacehil_cli(), "validate", Fixture.log], capture_output=True,
                           text=True, timeout=120)
        if v.returncode != 0 or not os.path.isfile(Fixture.val):
            raise RuntimeError(f"spacehil validate failed ({v.returncode}): {v.stderr}")
    else:
        generate(Fixture.log, Fixture.val, friction=True)
    Fixture.frames = os.path.join(Fixture.tmp, "frames")
    os.makedirs(Fixture.frames)
    # spacehil render's names: fig07_<scene>_t<time>.png, plus its composite fig07.png.
    for name in FRAMES + ["fig07.png", "other.png"]:
        img = np.random.default_rng(1).random((60, 80, 3))
        mpimg.imsave(os.path.join(Fixture.frames, name), img)
    Fixture.out = os.path.join(Fixture.tmp, "report")
    Fixture.result = run_report("--log", Fixture.log, "--validation", Fixture.val,
                                "--frames", Fixture.frames, "--out", Fixture.out)


def tearDownModule():
    if Fixture.tmp:
        shutil.rmtree(Fixture.tmp, ignore_errors=True)


class GoodReport(unittest.TestCase):
    def setUp(self):
        r = Fixture.result
        self.assertEqual(r.returncode, 0, f"report failed: {r.stderr}")
        self.index = os.path.join(Fixture.out, "index.html")
        with open(self.index, encoding="utf-8") as f:
            self.html = f.read()

    def test_quiet_off_a_terminal(self):
        self.assertEqual(Fixture.result.stdout, "")
        self.assertEqual(Fixture.result.stderr, "")

    def test_one_png_and_svg_per_paper_figure_8_to_17(self):
        self.assertEqual([s.number for s in FIGURES], list(range(8, 18)))
        self.assertEqual(FIGURE_COUNT, len(FIGURES))
        for spec in FIGURES:
            self.assertTrue(spec.stem.startswith(f"fig{spec.number:02d}_"), spec.stem)
            for ext in ("png", "svg"):
                self.assertTrue(os.path.isfile(os.path.join(Fixture.out, f"{spec.stem}.{ext}")))

    def test_every_png_decodes_and_has_data(self):
        for spec in FIGURES:
            assert_png_has_data(self, os.path.join(Fixture.out, f"{spec.stem}.png"))

    def test_every_svg_parses_and_labels_time_and_units(self):
        for spec in FIGURES:
            path = os.path.join(Fixture.out, f"{spec.stem}.svg")
            root = ET.parse(path).getroot()
            self.assertTrue(root.tag.endswith("svg"), path)
            text = " ".join(t for t in root.itertext())
            self.assertIn("time [s]", text, path)
            for unit in FIGURE_UNITS[spec.number]:
                self.assertIn(unit, text, f"{path}: no axis in {unit}")
            self.assertGreaterEqual(len(root.findall(".//{http://www.w3.org/2000/svg}path")), 20,
                                    f"{path}: hardly anything drawn")

    def test_optional_parts_are_drawn(self):
        # The validation file has the simulation spline and the polynomial-driven simulation.
        def svg_text(stem):
            return " ".join(ET.parse(os.path.join(Fixture.out, f"{stem}.svg")).getroot().itertext())
        self.assertIn("the simulation's", svg_text("fig08_joint_angles"))
        self.assertIn("polynomial input", svg_text("fig11_ee_pose_differences"))
        self.assertIn("polynomial input", svg_text("fig13_satellite_pose_differences"))
        self.assertIn("driven by the polynomial:", self.html)
        self.assertIn("simulation spline max [deg]", self.html)

    def test_torque_tables_leave_peaks_out_like_figure_17(self):
        self.assertIn("max outside peaks [N m]", self.html)
        self.assertRegex(self.html, r"max [0-9.e+-]+ N m outside the peaks")

    def test_html_parses_and_every_reference_exists(self):
        parser = Links()
        parser.feed(self.html)
        parser.close()
        self.assertIn("html", parser.tags)
        self.assertTrue(parser.refs)
        for ref in parser.refs:
            if ref.startswith("data:image/png;base64,"):
                continue
            if ref.startswith("#"):
                self.assertIn(ref[1:], parser.ids, f"dangling anchor {ref}")
                continue
            self.assertNotIn("://", ref, f"external link {ref}")
            self.assertTrue(os.path.isfile(os.path.join(Fixture.out, ref)), f"missing {ref}")

    def test_html_is_self_contained(self):
        # 10 figures and 4 frames embedded; no file needed to see them.
        self.assertEqual(self.html.count("src='data:image/png;base64,"), 10 + len(FRAMES))
        self.assertNotIn("<script", self.html)
        self.assertNotIn("<link", self.html)

    def test_html_has_scenario_summaries_and_paper_table(self):
        for text in ("report_test", "short paper-like run", "Run summary", "Paper reported vs ours",
                     "several mm", "about 1-2 deg", "up to 3 deg", "tenths of N m",
                     "about 0.025 s (40 Hz)", "Validation summary", "noise sigma [deg]",
                     "max |sim - HIL|", "MuJoCo vs ours", "spline lambda", "with friction"):
            self.assertIn(text, self.html)

    def test_html_explains_the_spline_with_numbers(self):
        start = self.html.index("smoothing spline is the default")
        paragraph = self.html[start:self.html.index("</p>", start)]
        self.assertRegex(paragraph, r"reaches [0-9.]+ deg \(joint \d\)")

    def test_html_says_disturbances_were_injected_and_differences_grew(self):
        section = self.html[self.html.index("id='disturbances'"):]
        self.assertIn("long loop iterations", section)
        self.assertIn("encoder noise sigma 0.001 deg", section)
        self.assertRegex(section, r"The differences (grew|did not grow measurably)")

    def test_html_marks_a_fixture_and_only_a_fixture(self):
        self.assertEqual("Development fixture" in self.html, not Fixture.real_validation)

    def test_frames_are_copied_and_ordered_by_scene_then_time(self):
        for name in FRAMES:
            self.assertTrue(os.path.isfile(os.path.join(Fixture.out, name)), name)
        order = [self.html.index(f"href='{n}'") for n in
                 ("fig07_satellite_t06.6.png", "fig07_testbed_t00.0.png",
                  "fig07_testbed_t20.0.png", "fig07_testbed_t100.0.png")]
        self.assertEqual(order, sorted(order))
        self.assertEqual(self.html.count("<div class='frames'>"), 2)  # one row per scene
        self.assertIn(">testbed, t = 100 s</a>", self.html)
        self.assertNotIn("other.png", self.html)
        self.assertNotIn("'fig07.png'", self.html)


class FixtureGenerator(unittest.TestCase):
    """The development fixture keeps the validation layout the report reads, and is flagged.
    In-process and without figures: those are the same code as for a real file."""

    def test_fixture_is_accepted_and_flagged(self):
        val_path = os.path.join(Fixture.tmp, "fixture.validation.h5")
        generate(Fixture.log, val_path, friction=True)
        log = load_log(Fixture.log)
        val = load_validation(val_path, log)
        ctx = Context.make(log, val)
        settings = parse_scenario_yaml(log.attrs["scenario_yaml"])
        dist = disturbances(settings, log.data["faults"], ctx.long.index.size,
                            ctx.long.nominal, val.summary.get("verdict"))
        tables = "".join(summary_html(ctx, settings, dist))
        self.assertIn("with friction", tables)
        self.assertIn("Development fixture", hp.header_section(log, val, "now"))


class IdealRun(unittest.TestCase):
    """An ideal test-bed (1 s): no disturbances and no measured torques, said as such."""

    @classmethod
    def setUpClass(cls):
        cls.dir = os.path.join(Fixture.tmp, "ideal")
        run = subprocess.run([spacehil_cli(), "run", os.path.join(REPO, "scenarios", "ideal.yaml"),
                              "--duration", "1", "--out", cls.dir, "--quiet"],
                             capture_output=True, text=True, timeout=120)
        if run.returncode != 0:
            raise RuntimeError(f"spacehil run failed ({run.returncode}): {run.stderr}")
        log = os.path.join(cls.dir, "ideal.h5")
        val = os.path.join(cls.dir, "ideal.validation.h5")
        if Fixture.real_validation:
            subprocess.run([spacehil_cli(), "validate", log, "--quiet"], check=True,
                           capture_output=True, timeout=120)
        else:
            generate(log, val)
        cls.out = os.path.join(cls.dir, "report")
        cls.result = run_report("--log", log, "--validation", val, "--out", cls.out)

    def test_report_is_written_with_valid_figures(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        for spec in FIGURES:
            assert_png_has_data(self, os.path.join(self.out, f"{spec.stem}.png"))

    def test_says_no_disturbances(self):
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        section = page[page.index("id='disturbances'"):]
        self.assertIn("None: no command was delayed or dropped", section)
        self.assertNotIn("The differences grew", section)

    def test_says_torques_were_not_measured(self):
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            self.assertIn("The robot reported no joint torques", f.read())

    def test_a_run_without_target_has_no_capture_section(self):
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            self.assertNotIn("id='capture'", f.read())
        self.assertFalse(os.path.exists(os.path.join(self.out, "capture.png")))


def report_of_example(cls, folder, stem, extra=()):
    """Runs scenarios/FOLDER/STEM.yaml and `spacehil report` on its log (no frames) into
    cls.dir/report; sets cls.dir, cls.log, cls.out and cls.result."""
    cls.dir = os.path.join(Fixture.tmp, folder)
    run_scenario(os.path.join(REPO, "scenarios", folder, f"{stem}.yaml"), cls.dir)
    cls.log = os.path.join(cls.dir, f"{folder}_{stem}.h5")
    cls.out = os.path.join(cls.dir, "report")
    cls.result = subprocess.run([spacehil_cli(), "report", cls.log, "--no-frames", "--quiet",
                                 *extra, "--out", cls.out], capture_output=True, text=True,
                                timeout=300)


class CaptureReport(unittest.TestCase):
    """`spacehil report` on a capture run (the ideal major-axis example, docs/capture.md): the
    capture's outcomes and figure on the page, next to the paper's figures."""

    @classmethod
    def setUpClass(cls):
        report_of_example(cls, "capture", "major_axis_spin")

    def page(self):
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            return f.read()

    def test_report_has_the_capture_figure(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        assert_png_has_data(self, os.path.join(self.out, "capture.png"))
        texts = " ".join(e.text or "" for e in
                         ET.parse(os.path.join(self.out, "capture.svg")).iter())
        for title in ("fixture relative to the end effector", "phase", "momentum",
                      "kinetic energy", "target rate relative to the servicer",
                      "servicer attitude excursion", "grasp at"):
            self.assertIn(title, texts)

    def test_page_has_the_outcomes_from_the_log(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        page = self.page()
        section = page[page.index("id='capture'"):]
        with h5py.File(self.log, "r") as f:
            t_grasp = float(f.attrs["summary_capture_time_to_grasp"])
            success = float(f.attrs["summary_capture_success"])
        self.assertEqual(success, 1.0)
        self.assertIn("<td class='l'>yes</td>", section)
        self.assertIn(">done<", section)
        self.assertIn(hp.fmt(t_grasp), section)
        self.assertIn("href='#capture'", page)


class EmulationReport(unittest.TestCase):
    """`spacehil report` on an emulation run (docs/emulation.md): the emulation section with the
    gravity-compensation figure and the energy balance. The example's test-bed arm is
    robots/iiwa14_payload.urdf and its compensation model the same file, at rest with 0.05 N m
    torque noise: the model in use leaves two averaged noise samples (RMS 0.05 / sqrt 2 per
    joint), the emulated arm's own model (the paper's) the payload's weight."""

    @classmethod
    def setUpClass(cls):
        urdf = os.path.join(REPO, "scenarios", "robots", "iiwa14_payload.urdf")
        report_of_example(cls, "emulation", "identified_compensation_rest", ["--compensation-model", urdf])

    def test_page_has_the_emulation_section_and_figures(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        with open(os.path.join(self.out, "index.html"), encoding="utf-8") as f:
            page = f.read()
        self.assertIn("href='#emulation'", page)
        section = page[page.index("id='emulation'"):]
        self.assertIn("id='compensation_figure'", section)
        self.assertIn("id='emulation_figure'", section)
        self.assertIn("id='emulation_reference_figure'", section)
        for stem in ("compensation", "emulation", "emulation_reference"):
            assert_png_has_data(self, os.path.join(self.out, f"{stem}.png"))
        # The table's distance from the pure simulation is the validation file's, which h5py
        # recomputes from its two trajectories.
        with h5py.File(self.log.replace(".h5", ".validation.h5"), "r") as f:
            g = f["emulation_reference"]
            d = np.linalg.norm(g["r_ee_emulated_ine"][()] - g["r_ee_pure_ine"][()], axis=1)
        self.assertIn(f"{hp.fmt(d.max() * 1e3)} / {hp.fmt(d[-1] * 1e3)} mm", section)

    def test_residual_is_the_noise_with_the_matching_model_only(self):
        self.assertEqual(self.result.returncode, 0, self.result.stderr)
        with open(os.path.join(self.out, "compensation.json"), encoding="utf-8") as f:
            comp = json.load(f)
        labels = [m["label"] for m in comp["models"]]
        self.assertEqual(labels, ["in use: compensation_model", "the emulated arm (robot:)",
                                  "iiwa14_payload.urdf"])
        expected = 0.05 / math.sqrt(2.0)
        for m in (comp["models"][0], comp["models"][2]):
            self.assertGreater(m["rest"]["samples"], 900)
            for rms in m["rest"]["rms"]:
                self.assertGreater(rms, 0.85 * expected)
                self.assertLess(rms, 1.15 * expected)
        self.assertGreater(comp["models"][1]["rest"]["rms"][1], 20 * expected)


class Progress(unittest.TestCase):
    def test_progress_lines_on_a_terminal(self):
        master, slave = pty.openpty()
        env = dict(os.environ, PYTHONPATH=os.path.join(REPO, "python"),
                   PYTHONDONTWRITEBYTECODE="1")
        missing = os.path.join(Fixture.tmp, "absent.validation.h5")
        r = subprocess.run([PYTHON, "-m", "spacehil_report", "--log", Fixture.log,
                            "--validation", missing, "--out", os.path.join(Fixture.tmp, "p")],
                           stderr=slave, stdout=subprocess.PIPE, env=env, timeout=60)
        os.close(slave)
        text = os.read(master, 65536).decode()
        os.close(master)
        self.assertEqual(r.returncode, 2)
        self.assertIn("[1/13] reading", text)
        self.assertIn("[2/13] reading", text)
        self.assertIn("does not exist", text)


class CheckersCanFail(unittest.TestCase):
    """The image checks above must reject a blank image, or they prove nothing."""

    def test_blank_png_is_rejected(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "blank.png")
            mpimg.imsave(path, np.ones((400, 600, 3)))
            with self.assertRaises(AssertionError):
                assert_png_has_data(self, path)


class Timing(unittest.TestCase):
    def test_long_iteration_from_period_and_from_flag(self):
        t = np.arange(6) * 0.025
        period = np.array([0, 0.025, 0.025, 0.1, 0.025, 0.025])
        faults = np.array([0, 4, 0, 0, 0, 0], dtype=np.uint32)  # flag on row 1, stall in row 2
        li = long_iterations(t, period, faults, 0.025)
        self.assertEqual(li.index.tolist(), [2, 3])
        self.assertAlmostEqual(li.intervals[1][0], t[3] - 0.1)

    def test_ylim_leaves_out_masked_peaks(self):
        y = np.array([0.0, 1.0, 100.0, 1.0, 0.0])
        lo, hi = ylim_excluding([y], np.array([False, False, True, False, False]))
        self.assertLess(hi, 2.0)
        self.assertIsNone(ylim_excluding([y], np.zeros(5, dtype=bool)))


class BadInputs(unittest.TestCase):
    """Bad files: exit 2, one line naming the file and the problem, never a traceback."""

    def report(self, log=None, val=None, frames=None):
        args = ["--log", log or Fixture.log, "--validation", val or Fixture.val,
                "--out", os.path.join(Fixture.tmp, "bad_out")]
        if frames:
            args += ["--frames", frames]
        return run_report(*args)

    def assert_clean_failure(self, result, path, *words):
        self.assertEqual(result.returncode, 2, result.stderr)
        self.assertNotIn("Traceback", result.stderr)
        lines = result.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, result.stderr)
        self.assertIn(path, lines[0])
        for w in words:
            self.assertIn(w, lines[0])

    def copy(self, src, name):
        path = os.path.join(Fixture.tmp, name)
        shutil.copyfile(src, path)
        return path

    def test_missing_log(self):
        path = os.path.join(Fixture.tmp, "nope.h5")
        self.assert_clean_failure(self.report(log=path), path, "does not exist")

    def test_random_bytes_log(self):
        path = os.path.join(Fixture.tmp, "random.h5")
        with open(path, "wb") as f:
            f.write(np.random.default_rng(2).bytes(4096))
        self.assert_clean_failure(self.report(log=path), path, "not an HDF5 file")

    def truncated(self, src, name, fraction):
        path = os.path.join(Fixture.tmp, name)
        with open(src, "rb") as f:
            data = f.read()
        with open(path, "wb") as f:
            f.write(data[: int(len(data) * fraction)])
        return path

    def test_truncated_log(self):
        path = self.truncated(Fixture.log, "truncated.h5", 0.5)
        self.assert_clean_failure(self.report(log=path), path, "truncated")

    def test_truncated_validation(self):
        path = self.truncated(Fixture.val, "truncated.validation.h5", 0.33)
        self.assert_clean_failure(self.report(val=path), path, "truncated")

    def test_missing_dataset_in_validation(self):
        path = self.copy(Fixture.val, "missing.validation.h5")
        with h5py.File(path, "a") as f:
            del f["/torque/diff"]
        self.assert_clean_failure(self.report(val=path), path, "/torque/diff", "missing")

    def test_missing_dataset_in_log(self):
        path = self.copy(Fixture.log, "missing.h5")
        with h5py.File(path, "a") as f:
            del f["tau_measured"]
        self.assert_clean_failure(self.report(log=path), path, "tau_measured", "missing")

    def test_wrong_shape(self):
        path = self.copy(Fixture.val, "shape.validation.h5")
        with h5py.File(path, "a") as f:
            theta = f["/approximation/spline/theta"][()]
            del f["/approximation/spline/theta"]
            f["/approximation/spline/theta"] = theta[:, :6]
        self.assert_clean_failure(self.report(val=path), path, "/approximation/spline/theta",
                                  "shape")

    def test_bad_summary_json(self):
        path = self.copy(Fixture.val, "summary.validation.h5")
        with h5py.File(path, "a") as f:
            f.attrs["summary_json"] = "{not json"
        self.assert_clean_failure(self.report(val=path), path, "summary_json")

    def test_validation_of_another_log(self):
        path = self.copy(Fixture.val, "other.validation.h5")
        with h5py.File(path, "a") as f:
            f["/approximation/t"][...] = f["/approximation/t"][()] + 1.0
        self.assert_clean_failure(self.report(val=path), path, "another log")

    def test_frames_directory_missing(self):
        path = os.path.join(Fixture.tmp, "no_frames")
        self.assert_clean_failure(self.report(frames=path), path, "does not exist")


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0], "-v"])
