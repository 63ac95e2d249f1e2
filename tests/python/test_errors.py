"""C++ errors arrive as Python exceptions with the CLI's messages."""
import re

import numpy as np
import pytest

import spacehil
from conftest import cli, scenario_path

BAD = """name: bad
robot: iiwa14
controller:
  K_v: [1, -2, 1]
"""


def cli_error(*args):
    r = cli(*args, check=False)
    assert r.returncode == 2, r.stderr
    m = re.match(r"spacehil: error: (.*)\n", r.stderr)
    assert m, r.stderr
    return m.group(1)


def test_malformed_scenario_file_line_key_reason(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text(BAD)
    expected = cli_error("run", p, "--out", tmp_path / "o")
    assert re.match(r".*bad\.yaml:4:.*controller\.K_v\[1\].*", expected), expected
    with pytest.raises(spacehil.ScenarioError) as e:
        spacehil.run(str(p), out=tmp_path / "p")
    assert str(e.value) == expected
    with pytest.raises(ValueError):  # ScenarioError is a ValueError
        spacehil.Scenario.load(str(p))


def test_scenario_text_names_its_source():
    with pytest.raises(spacehil.ScenarioError, match=r"^<python>:4:.*controller\.K_v\[1\]"):
        spacehil.Scenario.from_yaml(BAD)


def test_missing_and_foreign_logs(tmp_path):
    missing = tmp_path / "none.h5"
    expected = cli_error("export", missing, "--csv", tmp_path / "csv")
    with pytest.raises(spacehil.RunLogError) as e:
        spacehil.read_log(missing)
    assert str(e.value) == expected
    not_h5 = tmp_path / "x.h5"
    not_h5.write_text("not hdf5")
    expected = cli_error("export", not_h5, "--csv", tmp_path / "csv")
    with pytest.raises(spacehil.RunLogError) as e:
        spacehil.read_log(not_h5)
    assert str(e.value) == expected


def test_setup_error(tmp_path):
    f = tmp_path / "file"
    f.write_text("")
    sc = spacehil.Scenario.load(scenario_path("ideal.yaml"))
    sc.duration = 0.01
    expected = cli_error("run", scenario_path("ideal.yaml"), "--duration", 0.01, "--out", f / "sub")
    with pytest.raises(spacehil.ExperimentSetupError) as e:
        spacehil.run(sc, out=f / "sub")
    assert str(e.value) == expected
