"""Fixtures of the Python-binding tests: the spacehil binary built beside the extension (its
output is the independent reference) and the repository's scenarios."""
import json
import os
import subprocess

import pytest

CLI = os.environ.get("SPACEHIL_CLI", "spacehil")
SOURCE_DIR = os.environ.get("SPACEHIL_SOURCE_DIR",
                            os.path.join(os.path.dirname(__file__), "..", ".."))


def scenario_path(name):
    return os.path.join(SOURCE_DIR, "scenarios", name)


def cli(*args, check=True):
    """Runs the spacehil binary; returns the CompletedProcess (text)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True)
    if check and r.returncode != 0:
        raise AssertionError("spacehil %s failed (%d): %s" % (" ".join(map(str, args)),
                                                             r.returncode, r.stderr))
    return r


def cli_json(*args):
    return json.loads(cli(*args).stdout)


@pytest.fixture
def out_dir(tmp_path):
    return tmp_path
