#!/usr/bin/env python3
"""Piovan and Byl's Figs 7 and 8: speed and apex-height regulation of the active SLIP on blind
rough terrain, run through `slipstep.experiment` and drawn with matplotlib.

The four bundled requests (data/experiments/: speed 2 -> 2.5 m/s and 2.3 -> 2 m/s, apex height
1.5 m and 1.7 m above the ground) run 12 jumps each with the touch-down angle fixed at 80 deg;
the take-off leg length is chosen per jump to meet the target from the ground sensed at the
foothold. The figure has one column per run: the CoM's apexes and footholds over x (top) and the
regulated quantity against its target per jump, from the start (bottom). Prints the steps each run took to reach
its target and its worst error afterwards.

Usage: PYTHONPATH=build/python python3 examples/python/regulation.py [-o regulation.png]
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402

import slipstep  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]
RUNS = [("speed_fig7a.json", "Fig 7a: speed 2 -> 2.5 m/s"), ("speed_fig7b.json", "Fig 7b: speed 2.3 -> 2 m/s"),
        ("height_fig8a.json", "Fig 8a: apex 1.5 m above ground"), ("height_fig8b.json", "Fig 8b: apex 1.7 m above ground")]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="regulation.png")
    args = parser.parse_args()

    fig, axes = plt.subplots(2, len(RUNS), figsize=(4 * len(RUNS), 6.5), constrained_layout=True)
    for column, (name, title) in enumerate(RUNS):
        run = slipstep.experiment(ROOT / "data" / "experiments" / name)
        steps = run["steps"]
        top, bottom = axes[0][column], axes[1][column]
        top.plot([s["apex"]["x"] for s in steps], [s["apex"]["y"] for s in steps], "o-", ms=3, label="apex")
        top.plot([s["foothold"]["x"] for s in steps], [s["foothold"]["y"] for s in steps], "v", color="saddlebrown",
                 label="foothold (ground)")
        top.set(title=title, xlabel="x [m]", ylabel="height [m]")
        top.legend(fontsize=7)
        # Jump 0 is the start (its apex above the flat lead-in, at height 0).
        start = run["start"]["apex"]["vx" if run["regulate"] == "speed" else "y"]
        bottom.plot(range(len(steps) + 1), [start] + [s["achieved"] for s in steps], "o-", ms=4, label="achieved")
        bottom.ticklabel_format(useOffset=False)
        bottom.axhline(run["target"], color="k", ls="--", lw=1, label="target")
        unit = "m/s" if run["regulate"] == "speed" else "m"
        what = "apex speed" if run["regulate"] == "speed" else "apex above the foothold"
        bottom.set(xlabel="jump", ylabel=f"{what} [{unit}]")
        bottom.legend(fontsize=7)
        print(f"{name}: {run['status']}, target {run['target']} {unit} reached after {run['steps_to_target']} "
              f"step(s), held: {run['held']}, worst error afterwards {run['worst_error_after_reach']:.2e} {unit}")
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
