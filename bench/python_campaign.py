#!/usr/bin/env python3
"""Campaign throughput on 1 and 2 Dask workers on this machine, one run each.

Runs the bundled 3-link campaign (data/campaigns/tamaddoni3_short.json) cut to its first
--seeds seeds (default 8: 48 runs of about 0.2 s, plan + MuJoCo execution) three ways, each into
a fresh folder: the C++ runner on one thread (`slipstep campaign --jobs 1`, the reference), then
`slipstep.campaign.run` on a LocalCluster of 1 and of 2 single-threaded worker processes. The
cluster's start-up is timed apart from the runs. Prints runs per minute for each, the 2-worker
speed-up over 1 worker, and checks that the three runs files hold the same lines (but for
timing). On a 2-core machine the speed-up is bounded by 2 and by the driver's share of a core.

Usage: PYTHONPATH=build/python python3 bench/python_campaign.py [--seeds 8] [--slipstep build/app/slipstep]
"""

import argparse
import json
import pathlib
import shutil
import subprocess
import tempfile
import time

import distributed

import slipstep.campaign

ROOT = pathlib.Path(__file__).resolve().parents[1]


def lines_without_timing(out):
    lines = {}
    for line in slipstep.campaign.read_runs(out):
        line.pop("timing")
        lines[line["run"]] = line
    return lines


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=8)
    parser.add_argument("--slipstep", default=str(ROOT / "build" / "app" / "slipstep"))
    args = parser.parse_args()

    source = ROOT / "data" / "campaigns" / "tamaddoni3_short.json"
    spec = json.loads(source.read_text())
    spec["seeds"]["count"] = args.seeds
    spec["name"] = f"bench_{spec['name']}_{args.seeds}seeds"
    for robot in spec["robots"]:  # the copy lives elsewhere: its model paths made absolute
        robot["model"] = str((source.parent / robot["model"]).resolve())
    work = pathlib.Path(tempfile.mkdtemp(prefix="slipstep-bench-campaign-"))
    spec_file = work / "campaign.json"
    spec_file.write_text(json.dumps(spec))
    try:
        t0 = time.perf_counter()
        subprocess.run([args.slipstep, "campaign", str(spec_file), "--out", str(work / "cpp"), "--jobs", "1", "--quiet"],
                       check=True)
        cpp_s = time.perf_counter() - t0
        runs = len(lines_without_timing(work / "cpp"))
        print(f"campaign {spec['name']}: {runs} runs")
        print(f"  C++ runner, 1 thread:       {cpp_s:7.2f} s  {60 * runs / cpp_s:7.1f} runs/min")
        rates = {}
        for workers in (1, 2):
            t0 = time.perf_counter()
            with slipstep.campaign.local_cluster(workers) as cluster, distributed.Client(cluster) as client:
                client.wait_for_workers(workers)
                # Every worker imports the package before the clock starts (the first import loads MuJoCo).
                client.run(lambda: __import__("slipstep.campaign"))
                start_s = time.perf_counter() - t0
                t1 = time.perf_counter()
                result = slipstep.campaign.run(spec_file, work / f"dask{workers}", client=client)
                run_s = time.perf_counter() - t1
            assert result["outcome"]["ran"] == runs
            assert lines_without_timing(work / f"dask{workers}") == lines_without_timing(work / "cpp"), \
                "the Dask lines differ from the C++ runner's"
            rates[workers] = 60 * runs / run_s
            print(f"  Dask, {workers} worker{'s' if workers > 1 else ' '}:            {run_s:7.2f} s  "
                  f"{rates[workers]:7.1f} runs/min  (cluster start {start_s:.1f} s)")
        print(f"  speed-up of 2 workers over 1: {rates[2] / rates[1]:.2f}x; lines equal to the C++ runner's: yes")
    finally:
        shutil.rmtree(work)


if __name__ == "__main__":
    main()
