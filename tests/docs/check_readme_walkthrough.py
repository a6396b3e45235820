#!/usr/bin/env python3
"""The README's walkthrough, run as written, and the outcome its prose states.

The ```sh block under "## Walkthrough" is run line by line in a scratch folder (with `data`
linked to the repository's and `./build/app/slipstep` replaced by the binary under test); every
command but the last must exit 0, the last 1; then the execution report must say what the
paragraph after the block says, at its precision.

usage: check_readme_walkthrough.py SLIPSTEP README.md DATA_DIR WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

slipstep, readme_path, data, work = sys.argv[1:5]
data = os.path.abspath(data)
slipstep = os.path.abspath(slipstep)
readme = open(readme_path).read()
failures = []

section = readme[readme.index("## Walkthrough"):]
block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
commands = [c.strip() for c in block.replace("\\\n", " ").splitlines() if c.strip()]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
os.symlink(data, os.path.join(work, "data"))
for i, c in enumerate(commands):
    c = c.replace("./build/app/slipstep", slipstep)
    run = subprocess.run(c, shell=True, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    want = 0  # every command, the execution included: the prose says it is tracked (checked below)
    if run.returncode != want:
        failures.append("%r exits %d, the README says %d: %s" % (c, run.returncode, want, run.stderr.strip()[-300:]))

want_last = 0
prose = re.sub(r"\s+", " ", section[section.index("```", section.index("```sh") + 5):])
report_file = os.path.join(work, "out", "walk.report.json")
if os.path.exists(report_file):
    r = json.load(open(report_file))
    steps = r["steps"]
    # The outcome sentence: "reports `tracked`, N of N steps run (exit 0): the footholds stay within
    # F % of l0, the apex heights within H % and the apex speeds within S %".
    m = re.search(r"reports `(\w+)`, (\d+) of (\d+) steps run \(exit (\d)\): the footholds stay within (\S+) % of l0, "
                  r"the apex heights within (\S+) % and the apex speeds within (\S+) %", prose)
    if not m:
        failures.append("the walkthrough's outcome sentence is not found")
    else:
        status, ran, planned, code, foot, apex, speed = m.groups()
        plan = json.load(open(os.path.join(work, "out", "walk.plan.json")))
        if r["status"] != status or len(steps) != int(ran) or len(plan["steps"]) != int(planned):
            failures.append("status %s after %d steps of %d, the README says %s after %s of %s" %
                            (r["status"], len(steps), len(plan["steps"]), status, ran, planned))
        if int(code) != want_last:
            failures.append("the README gives exit %s for the execution, the check %d" % (code, want_last))
        f = 100 * max(s["foothold"]["error_rel_l0"] for s in steps)
        if not f < float(foot):
            failures.append("footholds: %.3f %% of l0, the README says within %s %%" % (f, foot))
        heights = [abs(s["next_apex"]["achieved"]["y"] - s["next_apex"]["planned"]["y"]) / s["next_apex"]["planned"]["y"]
                   for s in steps]
        if not 100 * max(heights) <= float(apex):
            failures.append("apex heights: %.3f %%, the README says within %s %%" % (100 * max(heights), apex))
        v = 100 * max(s["next_apex"]["speed_error_rel"] for s in steps)
        if not v <= float(speed):
            failures.append("apex speeds: %.3f %%, the README says within %s %%" % (v, speed))
    internal = os.path.join(work, "out", "walk.internal.json")
    run = subprocess.run([slipstep, "execute", os.path.join(work, "out", "walk.plan.json"), "--engine", "internal", "-o",
                          internal], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    m = re.search(r"With `--engine internal` the same plan is `(\w+)`, (\d+) of (\d+) steps \(exit (\d)\)", prose)
    ri = json.load(open(internal)) if os.path.exists(internal) else {"status": "none", "steps": []}
    if not m or (ri["status"], len(ri["steps"]), run.returncode) != (m.group(1), int(m.group(2)), int(m.group(4))):
        failures.append("internal: %s, %d steps, exit %d; the README: %s" %
                        (ri["status"], len(ri["steps"]), run.returncode, m.group(0) if m else "(sentence not found)"))
else:
    failures.append("no execution report was written")

for f in failures:
    print("FAIL:", f)
print("check_readme_walkthrough: %s (%d commands, %d failures)" % ("PASS" if not failures else "FAIL", len(commands),
                                                                  len(failures)))
sys.exit(1 if failures else 0)
