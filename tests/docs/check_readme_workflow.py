#!/usr/bin/env python3
"""The README's elevation-map workflow (map -> slice -> plan -> execute -> view), run as written.

The ```sh block under "### Elevation maps" is run command by command in a scratch folder (with
`data` linked to the repository's and `./build/app/slipstep` replaced by the binary under
test). Each command must exit 0: the prose says the 3-link tracks the whole yard. Then the files the block names must be what the next section says:
the page of an execution, self-contained, of the plan's hops (as many as the prose says).

usage: check_readme_workflow.py SLIPSTEP README.md DATA_DIR WORK_DIR
"""
import json
import os
import re
import shutil
import subprocess
import sys

slipstep, readme_path, data, work = (os.path.abspath(a) for a in sys.argv[1:5])
readme = open(readme_path).read()
section = readme[readme.index("### Elevation maps"):]
block = re.search(r"```sh\n(.*?)```", section, re.S).group(1)
commands = [c.strip() for c in block.replace("\\\n", " ").splitlines() if c.strip()]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(os.path.join(work, "out"))
os.symlink(data, os.path.join(work, "data"))
failures = []
words = [c.split()[1] for c in commands]
if words != ["terrain", "plan", "execute", "view"]:
    failures.append(f"the block is not map -> slice -> plan -> execute -> view: {words}")
for c in commands:
    want = 0
    run = subprocess.run(c.replace("./build/app/slipstep", slipstep), shell=True, cwd=work,
                         capture_output=True, text=True)
    if run.returncode != want:
        failures.append(f"{c!r} exits {run.returncode}, expected {want}: {run.stderr.strip()[-300:]}")

page = os.path.join(work, "out", "yard.html")
if os.path.exists(page):
    html = open(page).read()
    d = json.loads(re.search(r'id="slipstep-data">(.*?)</script>', html, re.S).group(1))
    said = re.search(r"The plan crosses the 2 m in (\d+) hops", re.sub(r"\s+", " ", section[:section.index("### Planning")]))
    if not said:
        failures.append("the prose no longer says how many hops the plan crosses the yard in")
    elif d["kind"] != "execution" or len(d["plan"]["steps"]) != int(said.group(1)):
        failures.append(f"out/yard.html: kind {d['kind']}, {len(d['plan']['steps'])} planned steps "
                        f"(the README: an execution of {said.group(1)})")
    if re.search(r"<(script|link|img)[^>]*\s(src|href)=", html):
        failures.append("out/yard.html fetches something")
else:
    failures.append("no out/yard.html")

for f in failures:
    print("FAIL:", f)
print(f"{len(commands)} commands run, {len(failures)} failure(s)")
sys.exit(1 if failures else 0)
