"""Campaigns from Python: on a two-worker Dask LocalCluster the runs files and the summary are
the serial `slipstep campaign` run's (line for line, but for the `timing` of each run and the
summary's throughput and memory, which are measured), resuming runs nothing twice, a task that
raises is recorded as a failed run and the worker goes on, a killed worker's run is retried and
lost nowhere; the threads runner is the CLI's too."""

import json
import os
import pathlib
import subprocess
import sys
import tempfile

import pytest

distributed = pytest.importorskip("distributed")
import dask  # noqa: E402

import slipstep  # noqa: E402
import slipstep.campaign  # noqa: E402
from conftest import BINARY, DATA  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
# The workers are processes of their own: they find the package (PYTHONPATH from ctest) and the
# fault-injecting tasks here, and share a folder for the markers of faults that happen once.
os.environ["PYTHONPATH"] = os.pathsep.join([str(HERE), os.environ.get("PYTHONPATH", "")])
os.environ["SLIPSTEP_TEST_MARKERS"] = tempfile.mkdtemp(prefix="slipstep-markers-")

import campaign_tasks  # noqa: E402


def small_campaign():
    """The 3-link over 0.55 m of gaussian steps of 2 and 16 mm, three seeds: six runs of about
    0.2 s, successes and failures both (two plans stop short at 16 mm)."""
    return {"format": "slipstep.campaign/1", "name": "py_small", "seeds": {"first": 7, "count": 3},
            "robots": [{"model": str(DATA / "models" / "tamaddoni3.json"),
                        "start": {"apex": {"x": 0.0, "y": 0.18, "vx": 0.3}}, "goal": {"x": 0.55},
                        "planner": {"algorithm": "graph", "gait": "symmetric", "cost": "steps",
                                    "resolution": 0.01, "time_limit": 60},
                        "roughness": [0.002, 0.016],
                        "families": [{"name": "steps", "generator": {
                            "kind": "gaussian-steps", "length": 0.9, "step": 0.1, "lead_in": 0.25,
                            "edge_margin": 0.005}}]}]}


def lines_by_run(out):
    """Every run line of OUT without its measured timing, by run id (each run exactly once)."""
    lines = slipstep.campaign.read_runs(out)
    by_run = {}
    for line in lines:
        assert line["run"] not in by_run, f"{line['run']} is in the runs files twice"
        line.pop("timing")
        by_run[line["run"]] = line
    return by_run


def summary_without_measurements(out):
    summary = json.loads((pathlib.Path(out) / "summary.json").read_text())
    for robot in summary["robots"]:
        for measured in ("mean_run_s", "runs_per_minute_per_thread", "memory"):
            robot.pop(measured)
    return summary


@pytest.fixture(scope="module")
def spec_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("campaign") / "small.json"
    path.write_text(json.dumps(small_campaign()))
    return path


@pytest.fixture(scope="module")
def serial(spec_file):
    out = spec_file.parent / "serial"
    run = subprocess.run([BINARY, "campaign", str(spec_file), "--out", str(out), "--quiet"],
                         capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    lines = lines_by_run(out)
    assert len(lines) == 6
    outcomes = {line["success"] for line in lines.values()}
    assert outcomes == {True, False}, "the small campaign should have successes and failures both"
    return out


@pytest.fixture(scope="module")
def client():
    # One failure allowed per task: the always-dying run gives up after two workers, not four.
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        cluster = slipstep.campaign.local_cluster(2)
        c = distributed.Client(cluster)
        yield c
        c.close()
        cluster.close()


def test_two_dask_workers_write_the_serial_campaign(spec_file, serial, client, tmp_path):
    out = tmp_path / "dask"
    seen = []
    result = slipstep.campaign.run(spec_file, out, client=client, progress=lambda *p: seen.append(p))
    assert result["outcome"]["ran"] == 6 and result["outcome"]["skipped"] == 0
    assert result["outcome"]["workers"] == 2
    assert lines_by_run(out) == lines_by_run(serial)
    assert summary_without_measurements(out) == summary_without_measurements(serial)
    assert (out / "summary.csv").read_text() == (serial / "summary.csv").read_text()
    assert (out / "summary.svg").exists()
    assert [p[0] for p in seen] == [1, 2, 3, 4, 5, 6] and seen[-1][1] == 6
    # Every line was written whole, as the C++ writes it (its own text, not re-serialised): one
    # JSON object a line in the C++ writer's compact form, its `format` first with no space.
    # (Not compared with Python's json.dumps of it: nlohmann's shortest-digits printing is not
    # always Python's repr, e.g. 0.16758694700000001 for 0.167586947 in a measured time.)
    for raw in (out / "runs.jsonl").read_text().splitlines():
        assert isinstance(json.loads(raw), dict) and raw == raw.strip()
        assert raw.startswith('{"format":"slipstep.campaign_run/1",'), raw[:40]
    assert result["summary"]["runs"] == 6

    again = slipstep.campaign.run(spec_file, out, client=client)
    assert again["outcome"]["ran"] == 0 and again["outcome"]["skipped"] == 6
    assert len((out / "runs.jsonl").read_text().splitlines()) == 6


def test_the_runs_are_spread_over_both_workers(spec_file, serial, client, tmp_path):
    out = tmp_path / "spread"
    slipstep.campaign.run(spec_file, out, client=client, task=campaign_tasks.note_worker)
    markers = pathlib.Path(os.environ["SLIPSTEP_TEST_MARKERS"])
    pids = {(markers / f"ran-{i}").read_text() for i in range(6)}
    assert len(pids) == 2 and str(os.getpid()) not in pids
    assert lines_by_run(out) == lines_by_run(serial)


def test_resuming_a_serial_campaign_on_dask_runs_only_the_rest(spec_file, serial, client, tmp_path):
    out = tmp_path / "resumed"
    out.mkdir()
    first_two = (serial / "runs.jsonl").read_text().splitlines()[:2]
    (out / "runs.jsonl").write_text("\n".join(first_two) + "\n" + '{"format": "slipstep.campa')  # torn last line
    result = slipstep.campaign.run(spec_file, out, client=client)
    assert result["outcome"]["skipped"] == 2 and result["outcome"]["ran"] == 4
    assert lines_by_run(out) == lines_by_run(serial)


def test_a_task_that_raises_is_a_failed_run_and_the_workers_go_on(spec_file, serial, client, tmp_path):
    workers_before = set(client.scheduler_info()["workers"])
    out = tmp_path / "raises"
    result = slipstep.campaign.run(spec_file, out, client=client, task=campaign_tasks.raise_on_index_1)
    assert result["outcome"]["ran"] == 6
    lines, expected = lines_by_run(out), lines_by_run(serial)
    failed = [line for line in lines.values() if line["index"] == 1]
    assert len(failed) == 1
    assert failed[0]["success"] is False
    assert failed[0]["failure"]["stage"] == "error" and failed[0]["failure"]["reason"] == "error"
    assert "RuntimeError: injected fault in run 1" in failed[0]["failure"]["detail"]
    assert failed[0]["digest"] == expected[failed[0]["run"]]["digest"]
    for run_id, line in lines.items():
        if line["index"] != 1:
            assert line == expected[run_id]
    assert set(client.scheduler_info()["workers"]) == workers_before


def test_a_killed_worker_s_run_is_retried(spec_file, serial, client, tmp_path):
    out = tmp_path / "killed"
    result = slipstep.campaign.run(spec_file, out, client=client, task=campaign_tasks.die_once_on_index_2)
    marker = pathlib.Path(os.environ["SLIPSTEP_TEST_MARKERS"]) / "died-on-2"
    assert marker.exists(), "the fault was not injected"
    assert result["outcome"]["ran"] == 6
    assert lines_by_run(out) == lines_by_run(serial)
    client.wait_for_workers(2, timeout=60)


def test_a_run_that_kills_every_worker_is_recorded_and_nothing_else_is_lost(spec_file, serial, client, tmp_path):
    out = tmp_path / "always"
    result = slipstep.campaign.run(spec_file, out, client=client, task=campaign_tasks.always_die_on_index_3)
    assert result["outcome"]["ran"] == 6
    lines, expected = lines_by_run(out), lines_by_run(serial)
    failed = [line for line in lines.values() if line["index"] == 3]
    assert failed[0]["failure"]["stage"] == "error" and "KilledWorker" in failed[0]["failure"]["detail"]
    for run_id, line in lines.items():
        if line["index"] != 3:
            assert line == expected[run_id]
    client.wait_for_workers(2, timeout=60)


def test_the_threads_runner_is_the_cli_campaign(spec_file, serial, tmp_path):
    out = tmp_path / "threads"
    result = slipstep.campaign.run_threads(spec_file, out, jobs=2)
    assert result["outcome"]["ran"] == 6 and not result["outcome"]["stopped"]
    assert lines_by_run(out) == lines_by_run(serial)
    assert result["summary"]["successes"] == summary_without_measurements(serial)["successes"]


def test_another_campaign_s_runs_are_refused(spec_file, serial, client, tmp_path):
    other = small_campaign()
    other["seeds"]["count"] = 2  # another version of py_small: another digest
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.campaign.run(other, serial, client=client)
    assert e.value.field == "--out" and "another version" in e.value.rule


def test_the_command_line_runs_on_a_scheduler(spec_file, serial, client, tmp_path):
    out = tmp_path / "cli"
    run = subprocess.run([sys.executable, "-m", "slipstep.campaign", str(spec_file), "--out", str(out),
                          "--scheduler", client.scheduler.address, "--quiet"],
                         capture_output=True, text=True, check=False, env=dict(os.environ))
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["outcome"]["ran"] == 6
    assert lines_by_run(out) == lines_by_run(serial)
    bad = subprocess.run([sys.executable, "-m", "slipstep.campaign", str(spec_file), "--shard", "3/2",
                          "--scheduler", client.scheduler.address], capture_output=True, text=True, check=False,
                         env=dict(os.environ))
    assert bad.returncode == 2 and "shard" in bad.stderr
