#!/usr/bin/env python3
"""slipstep.jumps throughput against the C++ closed form, one run on this machine.

Maps 1,000,000 feasible jumps (64 different apexes and angles, tiled, so caches and branch
predictors cannot learn one input; the same spread as the C++ benchmark's cases) through
`slipstep.jumps`, best of 5 in CPU time, and reads the C++ CPU time of the same map with the
actuator check from `slipstep_bench` (closed_form/symmetric/actuator_check, median of 3).
Prints both per jump and their ratio against the target (within 2x of C++).

Usage: PYTHONPATH=build/python python3 bench/python_jumps.py [--bench build/bench/slipstep_bench]
"""

import argparse
import json
import pathlib
import re
import subprocess
import time

import numpy as np

import slipstep

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bench", default=str(ROOT / "build" / "bench" / "slipstep_bench"))
    parser.add_argument("--n", type=int, default=1_000_000)
    args = parser.parse_args()

    slip = json.loads((ROOT / "data" / "requests" / "jump_fig3.json").read_text())["slip"]
    rng = np.random.default_rng(1)
    y, vx, alpha = [], [], []
    while len(y) < 64:  # 64 feasible cases, as the C++ benchmark cycles through
        c = (rng.uniform(1.2, 1.6), rng.uniform(1.5, 2.5), rng.uniform(1.30, 1.45))
        if slipstep.jumps([c[0]], [c[1]], [c[2]], slip=slip)["status"][0] == 0:
            y.append(c[0]), vx.append(c[1]), alpha.append(c[2])
    reps = -(-args.n // 64)
    y, vx, alpha = (np.tile(np.array(v), reps)[: args.n] for v in (y, vx, alpha))

    best = float("inf")
    for _ in range(5):
        t0 = time.process_time()
        out = slipstep.jumps(y, vx, alpha, slip=slip)
        best = min(best, time.process_time() - t0)
    assert (out["status"] == 0).all()
    python_ns = best / args.n * 1e9

    # slipstep_bench prints Google Benchmark's console table (its own reporter adds a summary):
    # the median row's CPU column is read, and CPU time is compared on both sides, so that a
    # machine busy with something else slows neither figure.
    run = subprocess.run([args.bench, "--benchmark_filter=closed_form/symmetric/actuator_check",
                          "--benchmark_repetitions=3", "--benchmark_report_aggregates_only=true"],
                         capture_output=True, text=True, check=True)
    row = re.search(r"^closed_form/symmetric/actuator_check_median\s+([\d.]+) ns\s+([\d.]+) ns", run.stdout, re.M)
    if not row:
        raise SystemExit("python_jumps: no median row in slipstep_bench's output")
    cpp_ns = float(row.group(2))
    ratio = python_ns / cpp_ns
    print(f"slipstep.jumps: {args.n} jumps in {best * 1e3:.1f} ms of CPU, {python_ns:.0f} ns per jump (best of 5)")
    print(f"C++ closed form with the actuator check (slipstep_bench, median of 3, CPU): {cpp_ns:.0f} ns per jump")
    print(f"ratio {ratio:.2f}  {'PASS' if ratio <= 2.0 else 'FAIL'} (<= 2)")
    return 0 if ratio <= 2.0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
