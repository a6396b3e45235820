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


def run_example(name, *args):
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / name), *args],
                         capture_output=True, text=True, env=dict(os.environ), check=False)
    assert run.returncode == 0, run.stderr
    return run.stdout


def is_png(path):
    return path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and path.stat().st_size > 10_000


def test_regulation_draws_figs_7_and_8(tmp_path):
    out = tmp_path / "regulation.png"
    printed = run_example("regulation.py", "-o", str(out))
    # The paper's targets, met (with l_to <= 1.2 m) after one jump and held to ~1e-14.
    for name, target in (("speed_fig7a", "2.5 m/s"), ("speed_fig7b", "2.0 m/s"), ("height_fig8a", "1.5 m"),
                         ("height_fig8b", "1.7 m")):
        assert f"{name}.json: completed, target {target} reached after 1 step(s), held: True" in printed
    assert is_png(out)


def test_the_dask_campaign_example_runs_and_plots(tmp_path):
    out, image = tmp_path / "campaign", tmp_path / "campaign.png"
    printed = run_example("campaign_dask.py", "--seeds", "2", "--workers", "2", "--out", str(out), "-o", str(image))
    assert "tamaddoni3_short_2seeds: 12 runs now, 0 already done, on 2 workers" in printed
    assert len((out / "runs.jsonl").read_text().splitlines()) == 12
    assert is_png(image)
    again = run_example("campaign_dask.py", "--seeds", "2", "--workers", "1", "--out", str(out), "-o", str(image))
    assert "0 runs now, 12 already done" in again
