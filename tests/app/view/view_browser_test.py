#!/usr/bin/env python3
"""`slipstep view` in a real browser (Debian's headless Chromium, chromedriver and Selenium).

usage: view_browser_test.py SLIPSTEP DATA_DIR ARTIFACT_DIR

Makes plans and executions with the CLI, writes their pages, opens each from its file and
checks, against the files the CLI wrote *beside* the page (the trajectory of `execute
--trajectory`, the plan's `plan --trajectory`, the report, the model file), never against the
page's own data:
- it loads with no console error or warning and fetches nothing;
- the slider (moved by keys, as a user would, and set) draws the robot where the trajectory
  says: its root at the row's base position, its links a chain of the model's link lengths, the
  CoM dot at the row's CoM; the step buttons go to the first row of the next step;
- play advances and pause stops; the drawing is 1:1 on screen until heights are exaggerated,
  then exactly the stated factor; the wheel zooms about the cursor, a drag pans;
- the table has a row per executed step, the first bad step marked as the report says;
- a plan's page draws the SLIP at `plan --trajectory`'s samples.
Screenshots go to ARTIFACT_DIR (view-execution.png, view-failed.png, view-plan.png)."""

import json
import math
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from webdriver import Browser  # noqa: E402

SLIPSTEP, DATA, ARTIFACTS = (os.path.abspath(a) for a in sys.argv[1:4])
os.makedirs(ARTIFACTS, exist_ok=True)
failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures += 1


def run(*args, ok_codes=(0,)):
    p = subprocess.run([SLIPSTEP, *args], capture_output=True, text=True)
    if p.returncode not in ok_codes:
        sys.exit(f"slipstep {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return p


work = tempfile.mkdtemp(prefix="slipstep-view-test-")


def path(name):
    return os.path.join(work, name)


# ---- inputs, made by the CLI ------------------------------------------------------------------
run("plan", f"{DATA}/requests/tamaddoni_rough.json", "-o", path("plan.json"), "--trajectory", path("plan_traj.json"))
# The internal plant tracks this plan (MuJoCo degrades it on the apex speed): a run with no bad step.
run("execute", path("plan.json"), "--engine", "internal", "-o", path("report.json"), "--trajectory", path("traj.json"))
run("view", path("report.json"), "--plan", path("plan.json"), "--trajectory", path("traj.json"), "-o", path("view.html"))
run("view", path("plan.json"), "-o", path("plan.html"))
# The elevation-map yard: 30 hops planned, the execution (MuJoCo) fails partway.
run("plan", f"{DATA}/requests/tamaddoni_yard.json", "-o", path("yard_plan.json"))
# Without its foot clearance the 3-link fails partway along the yard: a failed execution to view.
run("execute", path("yard_plan.json"), "-o", path("yard_report.json"), "--trajectory", path("yard_traj.json"),
    "--foot-clearance", "0", ok_codes=(1,))
run("view", path("yard_report.json"), "--plan", path("yard_plan.json"), "--trajectory", path("yard_traj.json"),
    "-o", path("yard.html"))

traj = json.load(open(path("traj.json")))
cols = {c: i for i, c in enumerate(traj["columns"])}
rows = traj["rows"]
report = json.load(open(path("report.json")))
model = json.load(open(f"{DATA}/models/tamaddoni3.json"))
link_lengths = [lk["length"] for lk in model["links"]]

# ---- the page fetches nothing --------------------------------------------------------------
for page in ("view.html", "plan.html", "yard.html"):
    html = open(path(page)).read()
    urls = set(re.findall(r"https?://[^\s\"'<>)]+", html)) - {"http://www.w3.org/2000/svg"}
    check(not urls, f"{page}: no address but the SVG namespace ({sorted(urls)[:3]})")
    check(not re.search(r"<(script|link|img|iframe)[^>]*\s(src|href)=", html), f"{page}: no external script, style or image")


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b)) and len(a) == len(b)


def expect_frame(b, i, what):
    """The drawn robot at frame i against traj row i."""
    d = b.script("return slipstepView.drawn();")
    row = rows[i]
    check(d["frame"] == i and abs(d["t"] - row[cols["t"]]) < 1e-12, f"{what}: frame {i} at t = {row[cols['t']]:.4f} s")
    check(close(d["com"], [row[cols["com.x"]], row[cols["com.y"]]], 1e-9),
          f"{what}: CoM dot at the row's com.x, com.y ({d['com']})")
    links = d["links"]
    check(close(links[0][:2], [row[cols["q.base_x"]], row[cols["q.base_y"]]], 1e-9),
          f"{what}: the root link starts at the row's base_x, base_y")
    lengths = [math.hypot(s[2] - s[0], s[3] - s[1]) for s in links]
    check(close(lengths, link_lengths, 1e-9), f"{what}: links of the model's lengths {link_lengths}")
    check(all(close(links[j][2:], links[j + 1][:2], 1e-9) for j in range(len(links) - 1)),
          f"{what}: each link starts where the one before ends")
    # the root's angle is the row's base_theta (the model's link 0 axis)
    ang = math.atan2(links[0][3] - links[0][1], links[0][2] - links[0][0])
    dtheta = (ang - row[cols["q.base_theta"]] + math.pi) % (2 * math.pi) - math.pi
    check(abs(dtheta) < 1e-9, f"{what}: the root link at the row's base_theta")
    return d


def errors_in(entries):
    return [e for e in entries if e.get("level") in ("SEVERE", "WARNING")]


def screen_scales(b):
    """Screen pixels per metre along x and along y, as the browser maps the robot's links: from
    the link that spans most in x, and the one that spans most in y (the browser's matrices are
    single precision: short spans would round)."""
    return b.script("""
      const svg = document.getElementById('scene');
      let bx = null, by = null;
      for (const l of document.querySelectorAll('#robot line')) {
        const x1 = +l.getAttribute('x1'), y1 = +l.getAttribute('y1'), x2 = +l.getAttribute('x2'), y2 = +l.getAttribute('y2');
        const m = l.getScreenCTM();
        const p = (x, y) => { const q = svg.createSVGPoint(); q.x = x; q.y = y; return q.matrixTransform(m); };
        const a = p(x1, y1), c = p(x2, y2);
        if (!bx || Math.abs(x2 - x1) > bx[0]) bx = [Math.abs(x2 - x1), Math.abs((c.x - a.x) / (x2 - x1))];
        if (!by || Math.abs(y2 - y1) > by[0]) by = [Math.abs(y2 - y1), Math.abs((c.y - a.y) / (y2 - y1))];
      }
      return [bx[1], by[1], bx[0], by[0]];""")[:2]


def world_under(view, rect, px, py):
    """The scene point (x, transformed y) under viewport pixel (px, py): the view box is centred
    in the element at the larger of its two scales (preserveAspectRatio xMidYMid meet)."""
    u = max(view[2] / rect[2], view[3] / rect[3])
    return (view[0] + view[2] / 2 + (px - rect[0] - rect[2] / 2) * u,
            view[1] + view[3] / 2 + (py - rect[1] - rect[3] / 2) * u)


with Browser() as b:
    # ---- an execution that tracked ----------------------------------------------------------
    b.open("file://" + path("view.html"))
    check(b.script("return !!(window.slipstepView && slipstepView.ready);"), "execution page: ready")
    log = b.console()
    check(not errors_in(log), f"execution page: no console error or warning ({errors_in(log)[:2]})")
    n = b.script("return slipstepView.frames;")
    check(n == len(rows), f"execution page: one frame per trajectory row ({n} of {len(rows)})")
    expect_frame(b, 0, "on load")
    b.keys("#slider", "\ue014" * 5)  # ArrowRight x5 on the focused slider
    expect_frame(b, 5, "slider, 5 x ArrowRight")
    for i in (len(rows) // 3, 2 * len(rows) // 3, len(rows) - 1):
        b.script("const s = document.getElementById('slider'); s.value = arguments[0];"
                 "s.dispatchEvent(new Event('input', {bubbles: true}));", i)
        expect_frame(b, i, f"slider set to {i}")
    b.script("slipstepView.setFrame(0);")
    b.click("#next-step")
    first1 = next(i for i, r in enumerate(rows) if r[cols["step"]] == 1)
    d = expect_frame(b, first1, "step >")
    check(d["step"] == 1 and d["currentRow"] == 1, "step >: step 1, its table row highlighted")
    b.click("#next-step")
    first2 = next(i for i, r in enumerate(rows) if r[cols["step"]] == 2)
    expect_frame(b, first2, "step > again")
    b.click("#prev-step")
    expect_frame(b, first1, "< step")
    b.click("#steps tbody tr:nth-child(4)")
    first3 = next(i for i, r in enumerate(rows) if r[cols["step"]] == 3)
    expect_frame(b, first3, "a click on the table's row of step 3")
    # play, then pause
    b.click("#play")
    time.sleep(0.8)
    d1 = b.script("return slipstepView.drawn();")
    check(d1["playing"] and d1["frame"] > first3, f"play: frames advance ({first3} -> {d1['frame']})")
    b.click("#play")
    f_paused = b.script("return slipstepView.drawn().frame;")
    time.sleep(0.3)
    d2 = b.script("return slipstepView.drawn();")
    check(not d2["playing"] and d2["frame"] == f_paused, "pause: the frame stays")
    expect_frame(b, d2["frame"], "after playing")
    # 1:1 on screen, then exaggerated by the stated factor
    sx, sy = screen_scales(b)
    check(sx > 0 and abs(sy / sx - 1) < 1e-5, f"1:1 by default: {sx:.1f} px/m across, {sy:.1f} px/m up")
    b.click("#exaggerate")
    factor = float(b.script("return document.getElementById('exaggeration-factor').textContent;"))
    sx, sy = screen_scales(b)
    check(factor >= 2 and abs(sy / sx - factor) < 1e-5 * factor, f"heights x{factor:g}: {sy / sx:.6f} on screen")
    d = expect_frame(b, d2["frame"], "exaggerated (the robot drawn in metres still)")
    b.click("#exaggerate")
    sx, sy = screen_scales(b)
    check(abs(sy / sx - 1) < 1e-5, "toggled back: 1:1")
    # zoom about the cursor, and pan
    rect = b.script("const r = document.getElementById('scene').getBoundingClientRect();"
                    "return [r.left, r.top, r.width, r.height];")
    cx, cy = int(rect[0] + 0.6 * rect[2]), int(rect[1] + 0.4 * rect[3])
    v0 = b.script("return slipstepView.drawn().view;")
    b.wheel(cx, cy, -300)
    v1 = b.script("return slipstepView.drawn().view;")
    p0, p1 = world_under(v0, rect, cx, cy), world_under(v1, rect, cx, cy)
    check(v1[2] < 0.8 * v0[2] and close(p0, p1, 1e-9 * v0[2]),
          f"wheel: zoomed in (view width {v0[2]:.4f} -> {v1[2]:.4f} m) about the point under the cursor")
    b.drag(cx, cy, 100, 0)
    v2 = b.script("return slipstepView.drawn().view;")
    upp = max(v1[2] / rect[2], v1[3] / rect[3])
    check(abs((v1[0] - v2[0]) - 100 * upp) < 2 * upp and abs(v2[1] - v1[1]) < 2 * upp,
          f"drag 100 px right: the view moves {(v1[0] - v2[0]) / upp:.1f} px left")
    b.click("#fit")
    check(close(b.script("return slipstepView.drawn().view;"), v0, 1e-9), "Fit: back to the whole drawing")
    nrows = b.script("return document.querySelectorAll('#steps tbody tr').length;")
    check(nrows == len(report["steps"]), f"table: a row per executed step ({nrows})")
    check(b.script("return slipstepView.drawn().firstBadRow;") == -1, "tracked: no row marked first bad")
    plots = b.script("return [document.querySelectorAll('#errors circle.err-foothold').length,"
                     " document.querySelectorAll('#errors line.tol').length];")
    check(plots == [len(report["steps"]), 4], f"error plots: a point per step, two tolerance lines a panel ({plots})")
    b.script("slipstepView.setFrame(Math.floor(slipstepView.frames / 2));")
    b.screenshot(os.path.join(ARTIFACTS, "view-execution.png"))
    check(not errors_in(b.console()), "execution page: still no console error after the interaction")

    # ---- an execution that failed -----------------------------------------------------------
    yrep = json.load(open(path("yard_report.json")))
    b.open("file://" + path("yard.html"))
    check(b.script("return !!(window.slipstepView && slipstepView.ready);"), "failed execution page: ready")
    check(not errors_in(b.console()), "failed execution page: no console error")
    d = b.script("return slipstepView.drawn();")
    check(d["firstBadRow"] == yrep["first_bad_step"],
          f"the first bad step marked: row {d['firstBadRow']}, report {yrep['first_bad_step']}")
    cls = b.script("return Array.from(document.querySelectorAll('#steps tbody tr')).map(r => r.className);")
    bad = [i for i, s in enumerate(yrep["steps"]) if not s["within_tolerance"]]
    check(all("bad" in cls[i] for i in bad), f"rows out of tolerance marked bad ({bad})")
    check("failed" in cls[-1], "the step it failed in marked failed")
    b.script("slipstepView.stepTo(arguments[0]);", yrep["first_bad_step"])
    b.screenshot(os.path.join(ARTIFACTS, "view-failed.png"))

    # ---- a plan -----------------------------------------------------------------------------
    ptraj = json.load(open(path("plan_traj.json")))
    pc = {c: i for i, c in enumerate(ptraj["columns"])}
    b.open("file://" + path("plan.html"))
    check(b.script("return slipstepView.ready && slipstepView.kind === 'plan';"), "plan page: ready")
    check(not errors_in(b.console()), "plan page: no console error")
    check(b.script("return slipstepView.frames;") == len(ptraj["rows"]),
          "plan page: one frame per `plan --trajectory` sample (both at 100 Hz)")
    for i in (0, 17, len(ptraj["rows"]) // 2, len(ptraj["rows"]) - 1):
        b.script("slipstepView.setFrame(arguments[0]);", i)
        d = b.script("return slipstepView.drawn();")
        r = ptraj["rows"][i]
        check(close(d["com"], [r[pc["com.x"]], r[pc["com.y"]]], 1e-9) and
              close(d["links"][0], [r[pc["foot.x"]], r[pc["foot.y"]], r[pc["com.x"]], r[pc["com.y"]]], 1e-9),
              f"plan page, frame {i} ({r[pc['phase']]}): the SLIP's CoM and leg at the sample")
    b.screenshot(os.path.join(ARTIFACTS, "view-plan.png"))

print(f"{failures} failure(s); screenshots in {ARTIFACTS}")
sys.exit(1 if failures else 0)
