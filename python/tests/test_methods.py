"""The contract's methods from Python against the CLI on the same inputs: segment, plan,
experiment, execute and walk give the CLI's documents (equal but for the plan's wall time),
requests are read from dicts or files with their relative paths, errors carry the field and the
rule, a plan's arrays are its steps, and Ctrl-C stops a long plan."""

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import slipstep
from conftest import DATA, cli_json, load


def without_wall_time(plan):
    plan = json.loads(json.dumps(plan))
    plan["stats"].pop("time_ms")
    return plan


def test_segment_is_the_cli_segmentation():
    code, cli = cli_json("segment", str(DATA / "terrains" / "tamaddoni_water.json"), "--resolution", "0.05", "--candidates", "--compact")
    assert code == 0
    assert slipstep.segment(load("terrains/tamaddoni_water.json"), 0.05) == cli
    assert "candidates" not in slipstep.segment(load("terrains/tamaddoni_water.json"))


@pytest.mark.parametrize("request_file", ["tamaddoni_water.json", "piovan_fig6.json"])
def test_plan_is_the_cli_plan(request_file):
    path = DATA / "requests" / request_file
    code, cli = cli_json("plan", str(path), "--compact")
    assert code == 0
    from_file = slipstep.plan(path)
    assert from_file["status"] == "reached"
    assert without_wall_time(from_file) == without_wall_time(cli)
    # The same request as a dict, its terrain_file resolved against base_dir.
    from_dict = slipstep.plan(load(f"requests/{request_file}"), base_dir=DATA / "requests")
    assert without_wall_time(from_dict) == without_wall_time(cli)


def test_plan_arrays_are_the_steps():
    plan = slipstep.plan(DATA / "requests" / "tamaddoni_rough.json")
    arrays = slipstep.plan_arrays(plan)
    n = len(plan["steps"])
    assert n >= 5 and arrays["foothold"].shape == (n, 2) and arrays["apex"].shape == (n, 3)
    for i, step in enumerate(plan["steps"]):
        assert tuple(arrays["foothold"][i]) == (step["foothold"]["x"], step["foothold"]["y"])
        assert tuple(arrays["next_apex"][i]) == (step["next_apex"]["x"], step["next_apex"]["y"], step["next_apex"]["vx"])
        assert arrays["l_to"][i] == step["l_to"] and arrays["alpha_td"][i] == step["alpha_td"]
    # Each step's apex is the one before's next apex: the rows chain.
    np.testing.assert_array_equal(arrays["apex"][1:], arrays["next_apex"][:-1])
    np.testing.assert_array_equal(slipstep.footholds(plan), arrays["foothold"])
    assert slipstep.plan_arrays({"steps": []})["foothold"].shape == (0, 2)


@pytest.mark.parametrize("kind,request_file", [("speed", "speed_fig7a.json"), ("height", "height_fig8a.json")])
def test_experiment_is_the_cli_experiment(kind, request_file):
    path = DATA / "experiments" / request_file
    code, cli = cli_json("experiment", kind, str(path), "--compact")
    assert code == 0
    assert slipstep.experiment(path, kind) == cli
    assert slipstep.experiment(path) == cli  # the file's own "regulate"
    request = load(f"experiments/{request_file}")
    del request["regulate"]
    assert slipstep.experiment(request, kind, base_dir=path.parent) == cli
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.experiment(request, base_dir=path.parent)
    assert e.value.field == "regulate"


def test_execute_is_the_cli_execution(tmp_path):
    plan = slipstep.plan(DATA / "requests" / "tamaddoni_rough.json")
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan))
    # The internal plant tracks this plan; MuJoCo runs every step and degrades on the apex speed
    # (exit 1), as the stored regression report of the same plan says.
    stored = load("regression/tamaddoni3_rough.report.json")["status"]
    for engine, status in (("internal", "tracked"), ("mujoco", stored)):
        code, cli = cli_json("execute", str(plan_file), "--engine", engine, "--compact")
        assert code == (0 if status == "tracked" else 1), engine
        report = slipstep.execute(plan, engine=engine)
        assert report == cli, engine
        assert report["engine"]["name"] == engine and report["status"] == status
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.execute(plan, engine="bullet")
    assert (e.value.field, e.value.rule) == ("engine", 'must be "mujoco" or "internal"')


def test_walk_is_the_cli_walk():
    path = DATA / "walks" / "slip_table1.json"
    code, cli = cli_json("walk", str(path), "--compact")
    assert code == 0
    assert slipstep.walk(path) == cli


def test_errors_name_the_field_and_the_rule(tmp_path):
    request = load("requests/tamaddoni_flat.json")
    request["start"]["apex"]["vx"] = -1.0
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.plan(request, base_dir=DATA / "requests")
    assert e.value.field == "start.apex.vx" and e.value.rule and str(e.value) == f"{e.value.field}: {e.value.rule}"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.plan(dict(request, speling=1), base_dir=DATA / "requests")
    assert e.value.field == "speling"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.plan(tmp_path / "missing.json")
    assert e.value.field == "(request)" and "missing.json" in e.value.rule
    bad = tmp_path / "bad.json"
    bad.write_text('{"start": ')
    with pytest.raises(slipstep.FieldError):
        slipstep.plan(bad)
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.segment({"profile": []})
    assert e.value.field.startswith("terrain")
    with pytest.raises(slipstep.FieldError):
        slipstep.plan(42)


def test_a_plan_short_of_its_goal_is_a_status_not_an_error():
    request = load("requests/tamaddoni_water.json")
    terrain = load("terrains/tamaddoni_water.json")
    terrain["forbidden"][1]["to"] = 0.9  # a pond no hop of the 3-link crosses
    del request["terrain_file"]
    request["terrain"] = terrain
    plan = slipstep.plan(request, base_dir=DATA / "requests")
    assert plan["status"] == "partial" and not plan["stats"]["time_limit_hit"]
    assert max(slipstep.footholds(plan)[:, 0]) < 0.4
    request["goal"] = {"x": 5.0}  # beyond the terrain's end: that is an error
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.plan(request, base_dir=DATA / "requests")
    assert e.value.field == "goal.x"


def slow_plan_request():
    """Fig 6's 48 m planned at once with variable take-off lengths on a 1 cm grid: about 45
    million jumps evaluated in 30 s, so it runs until its time limit."""
    request = load("requests/piovan_fig6.json")
    request["planner"].pop("horizon")
    request["planner"].update(gait="variable", resolution=0.01, time_limit=60)
    return request


def test_ctrl_c_stops_a_long_plan():
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals reach the main thread only")
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    t0 = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        slipstep.plan(slow_plan_request(), base_dir=DATA / "requests")
    elapsed = time.monotonic() - t0
    timer.cancel()
    assert elapsed < 3.0, f"the plan went on for {elapsed:.1f} s after Ctrl-C"


def test_a_plan_releases_the_gil():
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    t0 = time.monotonic()
    request = slow_plan_request()
    request["planner"]["time_limit"] = 0.5
    slipstep.plan(request, base_dir=DATA / "requests")
    t1 = time.monotonic()
    stop.set()
    counter.join()
    during = [t for t in ticks if t0 < t < t1]
    assert t1 - t0 > 0.3 and len(during) > 50, f"{len(during)} ticks in {t1 - t0:.2f} s"


def test_view_is_the_cli_page(tmp_path):
    """The viewer's page from Python is the CLI's, byte for byte: from files, from dicts, and
    with the trajectory inside the report (as execute returns it on request)."""
    import subprocess
    plan = slipstep.plan(DATA / "requests" / "tamaddoni_rough.json")
    plan_file = tmp_path / "plan.json"
    plan_file.write_text(json.dumps(plan))
    report = slipstep.execute(plan, engine="internal", trajectory={"rate": 100})
    trajectory = report.pop("trajectory")
    (tmp_path / "report.json").write_text(json.dumps(report))
    (tmp_path / "traj.json").write_text(json.dumps(trajectory))
    binary = os.environ["SLIPSTEP_BINARY"]
    subprocess.run([binary, "view", str(tmp_path / "report.json"), "--plan", str(plan_file), "--trajectory",
                    str(tmp_path / "traj.json"), "-o", str(tmp_path / "cli.html")], check=True, capture_output=True)
    cli = (tmp_path / "cli.html").read_text()
    assert slipstep.view(plan_file, tmp_path / "report.json", tmp_path / "traj.json") == cli
    assert slipstep.view(plan, report, trajectory, base_dir=DATA / "requests") == cli
    assert slipstep.view(plan, dict(report, trajectory=trajectory), out=tmp_path / "py.html",
                         base_dir=DATA / "requests") == cli
    assert (tmp_path / "py.html").read_text() == cli
    subprocess.run([binary, "view", str(plan_file), "-o", str(tmp_path / "plan.html")], check=True, capture_output=True)
    assert slipstep.view(plan) == (tmp_path / "plan.html").read_text()
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.view(plan, report, trajectory, rate=0, base_dir=DATA / "requests")
    assert e.value.field == "rate"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.view(plan, trajectory=trajectory)
    assert e.value.field == "trajectory"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.view(plan, report)
    assert e.value.field == "trajectory"
