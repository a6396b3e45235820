#!/usr/bin/env bash
# Plans Piovan and Byl's Fig 6 scenario (data/requests/piovan_fig6.json) under three sets of
# SLIP bounds and prints one table row each: the physical defaults the bundled request states,
# every bound open (what an absent bound meant before the defaults), and the paper's own
# actuator stroke of 20 % of l0 (section V). The README's "Fig 6 under the default bounds"
# table is this script's output.
# Usage: scripts/fig6-bounds.sh [path/to/slipstep]   (default: build/app/slipstep)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$root/build/app/slipstep}
[ -x "$bin" ] || { echo "fig6-bounds: no slipstep binary at $bin (give its path)" >&2; exit 2; }
python3 - "$bin" "$root" <<'PY'
import json, math, subprocess, sys, tempfile, os
bin, root = sys.argv[1:]
req = json.load(open(f"{root}/data/requests/piovan_fig6.json"))
req["terrain_file"] = f"{root}/data/terrains/piovan_fig6.json"
variants = [
    ("physical defaults (bundled request)", {}),
    ("every bound open (null)", {b: None for b in ("actuator", "l_to", "alpha_td", "t_stance")}),
    ("paper's stroke: actuator +-0.2 m, others open",
     {"actuator": {"min": -0.2, "max": 0.2}, "l_to": None, "alpha_td": None, "t_stance": None}),
]
print("| bounds | status | steps | alpha_td [deg] | actuator [m] | t_stance [s] |")
print("| --- | --- | --- | --- | --- | --- |")
for name, over in variants:
    r = json.loads(json.dumps(req))
    r["slip"].update(over)
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(r, f)
    out = subprocess.run([bin, "plan", f.name, "--compact"], capture_output=True, text=True)
    os.unlink(f.name)
    p = json.loads(out.stdout)
    s = p["steps"]
    if not s:
        print(f"| {name} | {p['status']} | 0 | - | - | - |")
        continue
    a = [math.degrees(x["alpha_td"]) for x in s]
    lo = min(x["actuator"]["min"] for x in s); hi = max(x["actuator"]["max"] for x in s)
    t = [x["t_stance"] for x in s]
    print(f"| {name} | {p['status']} | {len(s)} | {min(a):.1f} - {max(a):.1f} | {lo:+.2f} .. {hi:+.2f} | "
          f"{min(t):.3f} - {max(t):.3f} |")
PY
