"""Run logs, validation and campaign tables from Python against independent readers (h5py,
csv) and the CLI's own output."""
import csv
import json

import h5py
import numpy as np
import pytest

import spacehil
from conftest import cli, scenario_path


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    return spacehil.run(scenario_path("ideal.yaml"), out=d, duration=1.0), d


def test_read_log_equals_h5py(short_run):
    s, _ = short_run
    log = spacehil.read_log(s["log_path"])
    assert log.complete and not log.truncated and log.n_joints == 7
    assert log.records == s["log_records_written"]
    with h5py.File(s["log_path"], "r") as f:
        names = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        for name in names:
            leaf = name.split("/")[-1]
            if leaf not in log:
                continue
            ref = f[name][()].astype(float)
            assert log[leaf].shape == ref.shape, leaf
            np.testing.assert_array_equal(log[leaf], ref, err_msg=leaf)
            if "unit" in f[name].attrs:
                unit = f[name].attrs["unit"]
                assert log.units[leaf] == (unit.decode() if isinstance(unit, bytes) else unit), leaf
        assert log.summary["final_position_error"] == f.attrs["summary_final_position_error"]
    assert log.units["theta_measured"] == "rad"
    assert log["theta_measured"].shape == (log.records, 7)
    assert log["t"].shape == (log.records,)
    assert log.scenario.name == "ideal"


def test_validate_equals_cli(short_run, tmp_path):
    s, _ = short_run
    r = spacehil.validate(s["log_path"], out=tmp_path / "py.validation.h5")
    c = cli("validate", s["log_path"], "--out", tmp_path / "cli.validation.h5")
    assert r["table"] in c.stdout
    with h5py.File(tmp_path / "cli.validation.h5", "r") as f:
        ref = json.loads(f.attrs["summary_json"])
    assert r["summary"].keys() == ref.keys()
    for k in ref:
        if k not in ("created", "source_log", "timestamp"):
            assert r["summary"][k] == ref[k], k
    assert r["t"].shape == (s["log_records_written"],)
    assert r["spline_error"].shape == (s["log_records_written"], 7)
    assert r["path"] == str(tmp_path / "py.validation.h5")


def test_validate_of_an_emulation_run_has_the_pure_simulation(tmp_path):
    s = spacehil.run(scenario_path("emulation/contact_mockup.yaml"), out=tmp_path, duration=1.0)
    r = spacehil.validate(s["log_path"])
    e = r["emulation_reference"]
    with h5py.File(r["path"], "r") as f:
        for k, v in e.items():
            np.testing.assert_array_equal(v, f["emulation_reference"][k][()], err_msg=k)
    with h5py.File(s["log_path"], "r") as f:
        np.testing.assert_array_equal(e["r_ee_emulated_ine"], f["r_ee_ine"][()])
    d = np.linalg.norm(e["r_ee_emulated_ine"] - e["r_ee_pure_ine"], axis=1)
    np.testing.assert_allclose(e["ee_distance"], d, rtol=0, atol=1e-15)
    assert r["summary"]["emulation_reference"]["ee_distance_max_m"] == pytest.approx(d.max(), rel=1e-14)
    assert e["normal_force_pure"].max() > 5.0 and d.max() < 0.5e-3
    plain = spacehil.run(scenario_path("ideal.yaml"), out=tmp_path, duration=0.5)
    assert "emulation_reference" not in spacehil.validate(plain["log_path"])


def test_campaign_results_equal_csv(tmp_path):
    camp = tmp_path / "c.yaml"
    camp.write_text("base: %s\nseed: 5\nruns: 3\nsampling: random\n"
                    "overrides: {duration_s: 0.5, control_period_s: 0.002}\n"
                    "dispersions:\n  - key: satellite.mass_kg\n    uniform: {low: 0.8, high: 1.2}\n"
                    "    apply: scale\ncriteria:\n  - {outcome: final_position_error_m, max: 0.3}\n"
                    "logs: {first: 0, failures: false}\n" % scenario_path("ideal.yaml"))
    cli("campaign", camp, "--out", tmp_path / "out", "--no-figure")
    t = spacehil.read_campaign_results(tmp_path / "out")
    with open(tmp_path / "out" / "results.csv") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    assert list(t) == header and len(body) == 3
    for i, name in enumerate(header):
        col = t[name]
        assert len(col) == 3
        for j, row in enumerate(body):
            if col.dtype == object:
                assert col[j] == row[i]
            elif row[i] in ("", "nan"):  # empty, or an outcome that does not apply
                assert np.isnan(col[j]), name
            else:
                assert col[j] == float(row[i]), name
    mass = [c for c in header if "mass" in c]
    assert mass and t[mass[0]].dtype == float
