"""Shared by the pytest suite: where the build's `slipstep` binary and the data folder are
(ctest sets SLIPSTEP_BINARY and SLIPSTEP_DATA_DIR; run by hand, the defaults are the build tree)."""

import json
import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BINARY = os.environ.get("SLIPSTEP_BINARY", str(ROOT / "build" / "app" / "slipstep"))
DATA = pathlib.Path(os.environ.get("SLIPSTEP_DATA_DIR", str(ROOT / "data")))


def load(relative):
    with open(DATA / relative) as f:
        return json.load(f)


def cli_json(*args, input_text=None):
    """Runs the CLI and returns (exit code, its stdout as JSON)."""
    run = subprocess.run([BINARY, *args], input=input_text, capture_output=True, text=True, check=False)
    return run.returncode, json.loads(run.stdout)


@pytest.fixture
def fig3():
    return load("requests/jump_fig3.json")
