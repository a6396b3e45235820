#!/usr/bin/env python3
"""The next apex height of the active SLIP over touch-down angle and apex speed, as an image.

One call of `slipstep.jumps` maps a 400 x 400 grid of (alpha_td, vx) at one apex height through
the closed form (Piovan and Byl's Fig 3 SLIP: k/m = 500 1/s^2, l0 = 1 m) with a take-off leg
length l_to (default 1.05 m: the leg leaves longer than it landed, so the hop gains energy; at
l_to = l0 the symmetric map returns every feasible hop to its own height). Infeasible jumps are
left blank; white contours mark heights. Writes a PNG.

Usage: PYTHONPATH=build/python python3 examples/python/apex_map.py [-o apex_map.png] [--y 1.4]
       [--l-to 1.05]
"""

import argparse
import json
import pathlib
import time

import matplotlib

matplotlib.use("Agg")  # a file, no window
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import slipstep  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", default="apex_map.png")
    parser.add_argument("--y", type=float, default=1.4, help="apex height [m] (default 1.4)")
    parser.add_argument("--l-to", type=float, default=1.05, help="take-off leg length [m] (default 1.05)")
    parser.add_argument("--n", type=int, default=400, help="grid points per axis (default 400)")
    args = parser.parse_args()

    slip = json.loads((ROOT / "data" / "requests" / "jump_fig3.json").read_text())["slip"]
    alpha = np.linspace(0.9, 1.48, args.n)
    vx = np.linspace(0.5, 4.0, args.n)
    A, V = np.meshgrid(alpha, vx, indexing="xy")
    t0 = time.perf_counter()
    out = slipstep.jumps(args.y, V, A, slip=slip, l_to=args.l_to)
    seconds = time.perf_counter() - t0
    ok = out["status"] == 0
    next_y = np.where(ok, out["next_apex_y"], np.nan)

    fig, ax = plt.subplots(figsize=(7, 5), constrained_layout=True)
    image = ax.pcolormesh(np.degrees(alpha), vx, next_y, shading="auto", cmap="viridis")
    fig.colorbar(image, ax=ax, label="next apex height [m]")
    if ok.any():
        levels = np.linspace(np.nanmin(next_y), np.nanmax(next_y), 7)[1:-1]
        lines = ax.contour(np.degrees(alpha), vx, next_y, levels=levels, colors="white", linewidths=0.8)
        ax.clabel(lines, fmt="%.3f", fontsize=7)
    ax.set_xlabel("touch-down angle alpha_td [deg]")
    ax.set_ylabel("apex speed vx [m/s]")
    ax.set_title(f"active SLIP from a {args.y} m apex, take-off leg {args.l_to} m: next apex height")
    fig.savefig(args.output, dpi=120)
    print(f"{A.size} jumps in {seconds * 1e3:.1f} ms, {ok.mean() * 100:.1f} % feasible, next apex "
          f"{np.nanmin(next_y):.3f}-{np.nanmax(next_y):.3f} m; wrote {args.output}")


if __name__ == "__main__":
    main()
