#!/usr/bin/env python3
"""An execution campaign on a Dask LocalCluster, and its success rate against roughness.

Runs a bundled campaign (default data/campaigns/tamaddoni3_short.json: the 3-link hopping
0.55 m over gaussian steps of 1, 2 and 4 mm, with and without a pond, executed in MuJoCo) as
one Dask task per run on a LocalCluster of --workers processes, writing OUT/runs.jsonl and
OUT/summary.{json,csv,svg} exactly as `slipstep campaign` would (rerun it to resume). Then plots
each terrain family's success rate against roughness from the summary, and prints the rates.
--seeds cuts the campaign to its first N seeds (another campaign, so another OUT).

Usage: PYTHONPATH=build/python python3 examples/python/campaign_dask.py [--campaign FILE]
       [--seeds N] [--workers N] [--out DIR] [-o campaign.png]
"""

import argparse
import json
import os
import pathlib

import matplotlib

matplotlib.use("Agg")  # a file, no window
import distributed  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

import slipstep.campaign  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", default=str(ROOT / "data" / "campaigns" / "tamaddoni3_short.json"))
    parser.add_argument("--seeds", type=int, help="only the first N seeds (default: the campaign's own)")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="Dask worker processes (default: one per core)")
    parser.add_argument("--out", help="folder of the runs and the summary (default: out/campaigns/NAME)")
    parser.add_argument("-o", "--output", default="campaign.png")
    args = parser.parse_args()

    path = pathlib.Path(args.campaign)
    spec = json.loads(path.read_text())
    if args.seeds:
        spec["seeds"]["count"] = args.seeds
        spec["name"] = f"{spec['name']}_{args.seeds}seeds"
    with slipstep.campaign.local_cluster(args.workers) as cluster, distributed.Client(cluster) as client:
        result = slipstep.campaign.run(spec, args.out, client=client, base_dir=path.parent)
    outcome, summary = result["outcome"], result["summary"]
    print(f"{summary['campaign']}: {outcome['ran']} runs now, {outcome['skipped']} already done, on "
          f"{outcome['workers']} workers in {outcome['wall_s']:.1f} s; {summary['successes']} of "
          f"{summary['finished']} succeeded")

    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for robot in summary["robots"]:
        families = sorted({row["family"] for row in robot["rows"]})
        for family in families:
            rows = sorted((r for r in robot["rows"] if r["family"] == family), key=lambda r: r["roughness"])
            x = [1000 * r["roughness"] for r in rows]
            y = [100 * r["rate"] for r in rows]
            ax.plot(x, y, "o-", label=f"{robot['robot']} / {family}")
            for r in rows:
                print(f"  {robot['robot']} {family} sigma {1000 * r['roughness']:g} mm: "
                      f"{r['successes']}/{r['runs']} succeeded")
    ax.set(xlabel="roughness: sigma of the steps [mm]", ylabel="runs that succeed [%]", ylim=(-5, 105),
           title=summary["campaign"])
    ax.legend(fontsize=8)
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
