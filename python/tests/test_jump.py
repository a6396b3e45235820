"""The Python bindings of the closed-form jump against the C++ CLI on the same inputs (equal to
the bit: both are the same reader, map and writer), `jumps` against a loop of `jump`, errors that
carry their field and rule, and the GIL released while `jumps` runs."""

import math
import threading
import time

import numpy as np
import pytest

import slipstep
from conftest import cli_json


def without_comments(doc):
    return {k: v for k, v in doc.items() if not k.startswith("_")}


def test_jump_is_the_cli_result_to_the_bit(fig3, tmp_path):
    cases = [fig3,
             dict(fig3, l_to=1.05),
             dict(fig3, alpha_to=1.8),
             dict(fig3, alpha_td=0.3),  # infeasible: a status, not an error
             dict(fig3, foothold_height=0.12, apex={"x": 1.0, "y": 1.5, "vx": 2.3})]
    for n, request in enumerate(cases):
        path = tmp_path / f"request{n}.json"
        path.write_text(__import__("json").dumps(request))
        code, cli = cli_json("jump", str(path), "--compact")
        assert code in (0, 1)
        assert slipstep.jump(request) == cli, f"case {n}"
    assert slipstep.jump(cases[3])["status"] != "ok"


def test_keywords_fill_and_override_the_request(fig3):
    base = slipstep.jump(fig3)
    assert slipstep.jump(**without_comments(fig3)) == base
    higher = slipstep.jump(fig3, apex={"x": 0.0, "y": 1.5, "vx": 2.0})
    assert higher["apex"]["y"] == 1.5 and higher["next_apex"]["y"] != base["next_apex"]["y"]


def grid():
    rng = np.random.default_rng(5)
    n = 600
    return (rng.uniform(0.9, 1.8, n), rng.uniform(0.5, 4.0, n), rng.uniform(0.9, 1.5, n))


@pytest.mark.parametrize("takeoff", [None, "l_to", "alpha_to"])
def test_jumps_equal_a_loop_of_jump(fig3, takeoff):
    y, vx, alpha = grid()
    choice = {"l_to": np.linspace(0.9, 1.1, y.size), "alpha_to": np.linspace(1.6, 2.0, y.size)}.get(takeoff)
    kwargs = {takeoff: choice} if takeoff else {}
    out = slipstep.jumps(y, vx, alpha, slip=fig3["slip"], **kwargs)
    feasible = 0
    for i in range(y.size):
        request = {"slip": fig3["slip"], "apex": {"x": 0.0, "y": y[i], "vx": vx[i]}, "alpha_td": alpha[i]}
        if takeoff:
            request[takeoff] = choice[i]
        one = slipstep.jump(request)
        assert slipstep.STATUS[out["status"][i]] == one["status"], i
        if one["status"] != "ok":
            assert math.isnan(out["next_apex_y"][i])
            continue
        feasible += 1
        assert out["next_apex_x"][i] == one["next_apex"]["x"]
        assert out["next_apex_y"][i] == one["next_apex"]["y"]
        assert out["next_apex_vx"][i] == one["next_apex"]["vx"]
        assert out["foothold_x"][i] == one["foothold"]["x"]
        assert out["takeoff_vy"][i] == one["takeoff"]["vy"]
        assert out["l_to"][i] == one["l_to"] and out["alpha_to"][i] == one["alpha_to"]
        assert out["t_stance"][i] == one["t_stance"]
        assert out["t_flight"][i] == one["t_descent"] + one["t_ascent"]
        assert out["actuator_min"][i] == one["actuator"]["min"]
        assert out["actuator_max"][i] == one["actuator"]["max"]
    assert 100 < feasible < y.size, "the grid holds feasible and infeasible jumps"


def test_jumps_broadcast_and_keep_the_shape(fig3):
    y = np.linspace(1.2, 1.6, 5)[:, None]
    vx = np.linspace(1.5, 2.5, 4)[None, :]
    out = slipstep.jumps(y, vx, 1.396, slip=fig3["slip"])
    assert out["next_apex_y"].shape == (5, 4) and out["status"].dtype == np.int8
    one = slipstep.jump(fig3, apex={"x": 0.0, "y": float(y[2, 0]), "vx": float(vx[0, 3])}, alpha_td=1.396)
    assert out["next_apex_y"][2, 3] == one["next_apex"]["y"]


def test_errors_carry_the_field_and_the_rule(fig3):
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.jump(fig3, apex={"x": 0.0, "y": 1.4, "vx": -1.0})
    assert e.value.field == "apex.vx" and e.value.rule == "must be > 0 (forward motion)"
    assert str(e.value) == "apex.vx: must be > 0 (forward motion)"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.jump(fig3, spring=3)
    assert e.value.field == "spring" and "unknown field" in e.value.rule
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.jump({"apex": {"x": 0, "y": 1.4, "vx": 2}})
    assert e.value.field == "alpha_td" and e.value.rule == "is required"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.jumps([1.4], [2.0], [1.3], slip={"mass": -80})
    assert e.value.field == "slip.mass"
    with pytest.raises(slipstep.FieldError) as e:
        slipstep.jumps([1.4], [2.0], [1.3], l_to=1.0, alpha_to=1.8)
    assert e.value.field == "alpha_to"
    with pytest.raises(ValueError):  # NaN is not JSON: refused before C++
        slipstep.jump(fig3, alpha_td=float("nan"))
    # A bad element of an array is a status, not an error.
    out = slipstep.jumps([1.4, float("nan")], [2.0, 2.0], [1.396, 1.396], slip=fig3["slip"])
    assert slipstep.STATUS[out["status"][0]] == "ok" and slipstep.STATUS[out["status"][1]] == "invalid_input"


def test_jumps_release_the_gil(fig3):
    # While one thread maps 4 million apexes in C++, this thread keeps running Python: the
    # longest pause between its iterations stays far below the call's length, which it would
    # equal if the call held the GIL.
    n = 4_000_000
    y = np.full(n, 1.4)
    vx = np.full(n, 2.0)
    alpha = np.full(n, 1.396)
    started, done = threading.Event(), threading.Event()
    span = {}

    def work():
        started.set()
        t0 = time.perf_counter()
        slipstep.jumps(y, vx, alpha, slip=fig3["slip"])
        span["call"] = time.perf_counter() - t0
        done.set()

    t = threading.Thread(target=work)
    t.start()
    started.wait()
    longest, last, iterations = 0.0, time.perf_counter(), 0
    while not done.is_set():
        now = time.perf_counter()
        longest = max(longest, now - last)
        last = now
        iterations += 1
    t.join()
    assert span["call"] > 0.2, "the call must be long enough to tell"
    assert iterations > 1000
    assert longest < span["call"] / 4, (longest, span["call"])


def test_status_names():
    assert slipstep.STATUS[0] == "ok"
    assert "apex_too_low" in slipstep.STATUS and len(set(slipstep.STATUS)) == len(slipstep.STATUS)
