"""The Python examples run as the README shows them and write what they say."""

import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_apex_map_writes_its_image(tmp_path):
    out = tmp_path / "apex_map.png"
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "apex_map.py"), "-o", str(out),
                          "--n", "120"], capture_output=True, text=True, env=dict(os.environ), check=False)
    assert run.returncode == 0, run.stderr
    assert "14400 jumps" in run.stdout and "feasible" in run.stdout
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
