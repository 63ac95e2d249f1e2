"""The campaign page (`spacehil report DIR`, python/spacehil_report/campaign_report.py).

A small real campaign (48 short ideal runs, about half failing their criterion) is made with
the built binary; its page is checked for its figures and tables, and its numbers against
independent computations: SciPy's Spearman correlation against the matrix campaign.h5 holds
(computed in C++), the Python Wilson interval against the C++ one, the pass counts against
results.csv read with Python's csv.
"""
import csv
import html.parser
import os
import shutil
import subprocess
import tempfile
import unittest

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import numpy as np  # noqa: E402
from scipy import stats  # noqa: E402

from spacehil_report import campaign_report as cr  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
CLI = os.environ.get("SPACEHIL_CLI", "spacehil")

CAMPAIGN = """\
name: report_test
description: a short ideal campaign whose runs pass or fail by the gain they draw
base: {base}
seed: 3
runs: 48
sampling: latin_hypercube
overrides: {{duration_s: 2, control_period_s: 0.004}}
dispersions:
  - key: initial.theta_deg[1]
    uniform: {{low: -10, high: 10}}
    apply: add
  - key: controller.K_v
    uniform: {{low: 0.5, high: 2}}
  - key: satellite.mass_kg
    uniform: {{low: 0.8, high: 1.2}}
    apply: scale
  - key: faults.command_delay_cycles
    choice: {{values: [0, 2]}}
criteria:
  - {{outcome: final_position_error_m, max: 0.05}}
logs: {{first: 0, failures: false}}
"""


class Links(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for k in ("href", "src"):
            if k in a:
                self.refs.append(a[k])


def setUpModule():
    global TMP, DIR, PAGE
    TMP = tempfile.mkdtemp(prefix="spacehil_campaign_report_")
    path = os.path.join(TMP, "c.yaml")
    with open(path, "w") as f:
        f.write(CAMPAIGN.format(base=os.path.join(REPO, "scenarios", "ideal.yaml")))
    DIR = os.path.join(TMP, "out")
    r = subprocess.run([CLI, "campaign", path, "--out", DIR, "--no-figure", "--quiet"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([CLI, "report", DIR], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    PAGE = os.path.join(DIR, "campaign_report", "index.html")
    assert r.stdout.strip() == "report: " + PAGE, r.stdout


def tearDownModule():
    shutil.rmtree(TMP, ignore_errors=True)


class CampaignPage(unittest.TestCase):
    def test_every_figure_decodes_and_has_data(self):
        d = os.path.dirname(PAGE)
        stems = ["campaign_histograms", "campaign_cdfs", "campaign_scatter",
                 "campaign_pass_vs_inputs", "campaign_sensitivity"]
        for s in stems:
            img = mpimg.imread(os.path.join(d, s + ".png"))
            self.assertGreater(img.shape[1], 500, s)
            self.assertGreater(np.std(img[..., :3]), 0.02, f"{s} looks blank")
            self.assertTrue(os.path.getsize(os.path.join(d, s + ".svg")) > 1000, s)

    def test_html_references_exist_and_sections_are_there(self):
        text = open(PAGE, encoding="utf-8").read()
        p = Links()
        p.feed(text)
        for ref in p.refs:
            if ref.startswith("#"):
                self.assertIn(ref[1:], p.ids)
            elif not ref.startswith("data:"):
                self.assertTrue(os.path.exists(os.path.join(os.path.dirname(PAGE), ref)), ref)
        for section in ("campaign", "success", "outcomes", "sensitivity", "worst", "fig04"):
            self.assertIn(section, p.ids)
        self.assertIn("--run N", text)

    def test_pass_count_and_interval_agree_with_the_table_and_cpp(self):
        rows = list(csv.DictReader(open(os.path.join(DIR, "results.csv"))))
        k = sum(r["pass"] == "1" for r in rows)
        self.assertTrue(0 < k < len(rows), "the campaign should have passed and failed runs")
        text = open(PAGE, encoding="utf-8").read()
        self.assertIn(f"{k} of {len(rows)} runs passed every criterion", text)
        with h5py.File(os.path.join(DIR, "campaign.h5"), "r") as f:
            lo, hi = cr.wilson(k, len(rows))
            self.assertAlmostEqual(f["statistics"].attrs["pass_ci_low"], lo, places=12)
            self.assertAlmostEqual(f["statistics"].attrs["pass_ci_high"], hi, places=12)

    def test_spearman_matrix_agrees_with_scipy(self):
        with h5py.File(os.path.join(DIR, "campaign.h5"), "r") as f:
            rows = f["statistics/spearman"].attrs["rows"].decode().split(",")
            cols = f["statistics/spearman"].attrs["columns"].decode().split(",")
            m = f["statistics/spearman"][()]
            y = f["outcomes/final_position_error_m"][()]
            passed = f["pass"][()].astype(float)
            for j, name in enumerate(cols):
                x = f["inputs"][name][()]
                self.assertAlmostEqual(m[rows.index("final_position_error_m"), j],
                                       stats.spearmanr(x, y).statistic, places=10)
                self.assertAlmostEqual(m[rows.index("pass"), j], stats.spearmanr(x, passed).statistic,
                                       places=10)
            # The gain decides success here: it is what the page ranks first for "pass".
            self.assertEqual(cr.Campaign(os.path.join(DIR, "campaign.h5")).ranked_inputs("pass")[0],
                             "controller.K_v")

    def test_not_a_campaign_is_refused(self):
        empty = os.path.join(TMP, "empty")
        os.makedirs(empty, exist_ok=True)
        r = subprocess.run([CLI, "report", empty], capture_output=True, text=True)
        self.assertEqual(r.returncode, 2)
        self.assertIn("campaign.h5", r.stderr)


class PassByClass(unittest.TestCase):
    def test_classes_of_equal_count_and_discrete_values(self):
        x = np.arange(100.0)
        rows = cr.pass_by_class(x, x < 50, classes=4)
        self.assertEqual([r[4] for r in rows], [25, 25, 25, 25])
        self.assertEqual([r[3] for r in rows], [25, 25, 0, 0])
        rows = cr.pass_by_class(np.array([0, 0, 1, 1, 1, 2.0]), np.array([1, 0, 1, 1, 1, 0], bool))
        self.assertEqual([(r[2], r[3], r[4]) for r in rows], [(0, 1, 2), (1, 3, 3), (2, 0, 1)])

    def test_wilson_against_published_values(self):
        # Newcombe (1998), Table I, example (i): 81 of 263 -> 0.2553 to 0.3662.
        lo, hi = cr.wilson(81, 263)
        self.assertAlmostEqual(lo, 0.2553, places=4)
        self.assertAlmostEqual(hi, 0.3662, places=4)


class SaltelliPage(unittest.TestCase):
    """A Saltelli campaign's page: the S1/ST figure and table, from the indices campaign.h5 holds."""

    @classmethod
    def setUpClass(cls):
        text = CAMPAIGN.replace("runs: 48\nsampling: latin_hypercube", "sampling: saltelli\nbase_samples: 8")
        path = os.path.join(TMP, "saltelli.yaml")
        with open(path, "w") as f:
            f.write(text.format(base=os.path.join(REPO, "scenarios", "ideal.yaml")))
        cls.dir = os.path.join(TMP, "saltelli")
        r = subprocess.run([CLI, "campaign", path, "--out", cls.dir, "--no-figure", "--quiet"],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        r = subprocess.run([CLI, "report", cls.dir], capture_output=True, text=True)
        assert r.returncode == 0, r.stdout + r.stderr
        cls.page = os.path.join(cls.dir, "campaign_report", "index.html")

    def test_figure_and_table_show_the_stored_indices(self):
        img = mpimg.imread(os.path.join(os.path.dirname(self.page), "campaign_saltelli.png"))
        self.assertGreater(np.std(img[..., :3]), 0.02)
        with open(self.page, encoding="utf-8") as f:
            text = f.read()
        self.assertIn("First-order and total-effect indices", text)
        with h5py.File(os.path.join(self.dir, "campaign.h5"), "r") as f:
            s = f["statistics"]
            self.assertEqual(s["saltelli_total"].shape, (19, 4))  # 18 outcomes + pass, 4 factors
            rows = s["saltelli_total"].attrs["rows"].decode().split(",")
            cols = s["saltelli_total"].attrs["columns"].decode().split(",")
            i = rows.index("final_position_error_m")
            j = int(np.nanargmax(s["saltelli_total"][i]))
            st, lo, hi = (s[k][i, j] for k in ("saltelli_total", "saltelli_total_low", "saltelli_total_high"))
        # The page's row for the outcome names the factor of the largest ST and its value.
        self.assertIn(f"<td>{cols[j]}</td>", text)
        self.assertIn(f"{st:.2f} [{lo:.2f}, {hi:.2f}]", text)


if __name__ == "__main__":
    unittest.main()
