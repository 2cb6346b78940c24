"""Shared fixtures: the repository root as the working folder (run files name their linked
files relative to it) and the `gait` command line to compare with."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(autouse=True)
def at_repo_root(monkeypatch):
    monkeypatch.chdir(REPO)


@pytest.fixture
def gait():
    """Runs the `gait` binary (GAIT_BIN, or the release build) and returns its stdout."""
    binary = os.environ.get("GAIT_BIN", str(REPO / "target" / "release" / "gait"))
    if not os.path.exists(binary):
        pytest.fail(f"no gait binary at {binary}: run `make build` (or set GAIT_BIN)")

    def run(*args):
        done = subprocess.run([binary, *args], cwd=REPO, capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
        return done.stdout

    return run


def canonical(value):
    """JSON text with sorted keys: equal for equal results, to the last bit of every float."""
    return json.dumps(value, sort_keys=True)
