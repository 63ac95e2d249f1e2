"""spacehil.run equals `spacehil run` bit for bit: every dataset of the two HDF5 logs (read with
h5py, an independent reader) and every summary attribute, except those that measure the wall
clock (compute time)."""
import h5py
import numpy as np
import pytest

import spacehil
from conftest import cli, scenario_path

WALL_CLOCK = {"compute_time"}


def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = (obj[()], dict(obj.attrs))
        f.visititems(visit)
        attrs = dict(f.attrs)
    return out, attrs


@pytest.mark.parametrize("scenario,duration", [("ideal.yaml", 2.0), ("paper.yaml", 0.5)])
def test_python_run_equals_cli_run(tmp_path, scenario, duration):
    path = scenario_path(scenario)
    cli("run", path, "--out", tmp_path / "cli", "--duration", duration, "--quiet")
    s = spacehil.run(path, out=tmp_path / "py", duration=duration)
    assert s["status"] == "completed", s["message"]
    assert s["log_path"].startswith(str(tmp_path / "py"))
    name = spacehil.load_scenario(path).name
    a, a_attrs = datasets(tmp_path / "cli" / (name + ".h5"))
    b, b_attrs = datasets(s["log_path"])
    assert a.keys() == b.keys()
    assert len(a) > 20
    for key in a:
        if key.split("/")[-1] in WALL_CLOCK:
            continue
        va, vb = a[key][0], b[key][0]
        assert va.dtype == vb.dtype, key
        # Bit for bit: the byte images are the same (NaN-safe, -0.0 distinguished).
        assert np.asarray(va).tobytes() == np.asarray(vb).tobytes(), key
        assert a[key][1] == b[key][1], key
    timing = ("compute_", "wall", "log_writer", "created", "timestamp")
    summary_keys = [k for k in a_attrs if k.startswith("summary_")]
    assert "summary_final_position_error" in summary_keys
    for k in summary_keys:
        if any(t in k for t in timing):
            continue
        assert a_attrs[k] == b_attrs[k], k
    # The returned summary is the log's.
    assert s["final_position_error"] == b_attrs["summary_final_position_error"]
    assert s["satellite_drift"] == b_attrs["summary_satellite_drift"]
    assert s["cycles"] == b_attrs["summary_cycles"]
    assert s["log_records_written"] == len(b["t"][0])


def test_run_takes_yaml_text_and_scenario_objects(tmp_path):
    sc = spacehil.Scenario.load(scenario_path("ideal.yaml"))
    sc.duration = 0.2
    s1 = spacehil.run(sc, out=tmp_path / "a")
    s2 = spacehil.run(sc.to_yaml(), out=tmp_path / "b")
    assert s1["cycles"] == s2["cycles"] == 200
    assert s1["final_position_error"] == s2["final_position_error"]


def test_run_releases_the_gil(tmp_path):
    import threading
    import time
    done = threading.Event()
    ticks = [0]

    def count():
        while not done.is_set():
            ticks[0] += 1
            time.sleep(0.001)
    t = threading.Thread(target=count)
    t.start()
    try:
        s = spacehil.run(scenario_path("ideal.yaml"), out=tmp_path, duration=2.0)
    finally:
        done.set()
        t.join()
    assert s["status"] == "completed"
    # The counter ran while the loop did (a held GIL would leave it near zero).
    assert ticks[0] > 0.1 * s["wall_time"] / 0.001


def test_ctrl_c_stops_the_run_and_closes_the_log(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time
    code = ("import spacehil\n"
            "try:\n"
            "    spacehil.run(%r, out=%r, duration=3600, write_log=True)\n"
            "except KeyboardInterrupt:\n"
            "    print('KeyboardInterrupt')\n" % (scenario_path("ideal.yaml"), str(tmp_path)))
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    log_path = tmp_path / "ideal.h5"
    for _ in range(200):
        if log_path.exists():
            break
        time.sleep(0.05)
    time.sleep(0.5)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert "KeyboardInterrupt" in out
    log = spacehil.read_log(log_path)
    assert log.complete, log.warnings          # closed cleanly
    assert 0 < log.records < 3600 * 1000        # stopped early
    assert log.summary["status"] == 4            # RunStatus::Interrupted
