#!/usr/bin/env python3
"""The README's execution tables and figures against the stored regression reports.

`test_execution` re-plans and re-executes every case in data/regression/ and fails when a
report changes (strict bounds); this check closes the chain to the README: every number the
README prints about those reports (the case-by-case table, the running biped's table and the
3-link's accuracies in prose) must be the report's value at the precision printed. A README
number is a string like "0.0011", "1.3e-11", "31.7 N m" or "1190": it matches a value v when
|v - printed| <= half a unit of its last significant digit (trailing zeros of an integer are
not significant). "< X" means v < X.

usage: check_readme_tables.py README.md DATA_DIR
       check_readme_tables.py --print DATA_DIR   (the two tables as they should read)
       check_readme_tables.py --print-campaigns DATA_DIR   (data/campaigns/README.md's table)
"""
import json
import math
import os
import re
import sys

failures = []


def fail(what):
    failures.append(what)


def last_digit_unit(text, integer_zeros_significant=False):
    """Half-unit tolerance of a printed number: "0.0011" -> 5e-5, "1190" -> 5, "8e-05" -> 5e-6;
    "80" -> 0.5 when an integer's trailing zeros are significant (percentages, counts)."""
    m = re.fullmatch(r"-?(\d+)(?:\.(\d+))?(?:e([-+]?\d+))?", text)
    if not m:
        raise ValueError("not a number: %r" % text)
    whole, frac, exp = m.group(1), m.group(2), int(m.group(3) or 0)
    if frac is not None:
        place = -len(frac)
    else:
        place = len(whole) - len(whole.rstrip("0")) if whole.strip("0") and not integer_zeros_significant else 0
    return 0.5 * 10.0 ** (place + exp)


def matches(printed, value, integer_zeros_significant=False):
    printed = printed.strip()
    if printed.startswith("<"):
        return value is not None and abs(value) < float(printed[1:].strip())
    if printed == "-":
        return value is None
    if value is None or not math.isfinite(value):
        return False
    return abs(value - float(printed)) <= last_digit_unit(printed, integer_zeros_significant) * (1 + 1e-9)


def expect(label, printed, value, integer_zeros_significant=False):
    if not matches(printed, value, integer_zeros_significant):
        fail("%s: README says %s, the stored report gives %r" % (label, printed, value))


def table_after(readme, heading_regex):
    """The first markdown table after the line matching heading_regex: a list of rows of cells."""
    lines = readme.splitlines()
    start = next((i for i, l in enumerate(lines) if re.search(heading_regex, l)), None)
    if start is None:
        fail("README: no line matches %r" % heading_regex)
        return []
    rows = []
    for l in lines[start + 1:]:
        s = l.strip()
        if s.startswith("|"):
            cells = [c.strip() for c in s.strip("|").split("|")]
            if not all(re.fullmatch(r"-+", c) for c in cells):
                rows.append(cells)
        elif rows:
            break
    return rows


def report(data, case, engine):
    name = case + (".report.json" if engine == "MuJoCo" else ".internal.report.json")
    return json.load(open(os.path.join(data, "regression", name)))


def steps_run(r):
    """The steps the README counts: up to the failing one (whose errors are not counted)."""
    steps = r["steps"]
    if r["status"] == "failed":
        return steps[:-1]
    return steps


def peak_torque(r):
    """Largest demanded torque over the steps run: N m without limits, else the ratio to the limit."""
    peaks = [t for s in steps_run(r) for t in s["torques"]]
    if any(t["limit"] for t in peaks):
        return "ratio", max(t["peak"] / t["limit"] for t in peaks if t["limit"])
    return "Nm", max(t["peak"] for t in peaks)


def check_case_table(readme, data):
    rows = table_after(readme, r"^### MuJoCo and the internal simulator, case by case")
    if len(rows) < 2:
        fail("case-by-case table: not found")
        return
    header, body = rows[0], rows[1:]
    if len(body) != 18:
        fail("case-by-case table: %d rows, the regression has 9 cases x 2 engines" % len(body))
    for cells in body:
        case, engine = cells[0], cells[1]
        r = report(data, case, engine)
        plan = json.load(open(os.path.join(data, "regression", case + ".plan.json")))
        run = steps_run(r)
        label = "%s on %s" % (case, engine)
        status = "%s (%d of %d)" % (r["status"], len(run), len(plan["steps"]))
        if cells[2] != status:
            fail("%s: README status %r, report %r" % (label, cells[2], status))
        t = r["totals"]
        expect(label + " foothold", cells[3], t["max_foothold_error_rel_l0"])
        expect(label + " apex height", cells[4], t["max_apex_height_error_rel"])
        expect(label + " apex speed", cells[5], t["max_apex_speed_error_rel"])
        if not run:  # failed in its first step: no step's torques or forces are counted
            for i, what in ((6, "peak torque"), (7, "min normal force")):
                if cells[i] != "-":
                    fail("%s: %s %r, but no step was run to its end" % (label, what, cells[i]))
        else:
            kind, peak = peak_torque(r)
            m = re.fullmatch(r"(\S+) (N m|of the limit)", cells[6])
            if not m or (m.group(2) == "N m") != (kind == "Nm"):
                fail("%s: peak torque cell %r, the report's torques are %s" % (label, cells[6], kind))
            else:
                expect(label + " peak torque", m.group(1), peak)
            expect(label + " min normal force", cells[7], min(s["min_normal_force"] for s in run))
        zmp = [s["zmp_margin"] for s in run if s["zmp_margin"] is not None]
        expect(label + " min ZMP margin", cells[8], min(zmp) if zmp else None)
        expect(label + " simulated time", cells[9], t["duration"])


def check_biped_table(readme, data):
    rows = table_after(readme, r"^  \| case \| steps \| foothold error / l0")
    # table_after starts below the matched header line, so every row is a case.
    if len(rows) != 3:
        fail("running biped table: %d rows, expected 3" % len(rows))
    for cells in rows:
        case = cells[0].split()[0]
        r = report(data, case, "internal")
        t = r["totals"]
        label = "running biped %s (internal)" % case
        if int(cells[1]) != len(r["steps"]):
            fail("%s: %s steps, the report has %d" % (label, cells[1], len(r["steps"])))
        expect(label + " foothold", cells[2], t["max_foothold_error_rel_l0"])
        expect(label + " apex height %", cells[3].rstrip(" %"), 100 * t["max_apex_height_error_rel"])
        expect(label + " apex speed %", cells[4].rstrip(" %"), 100 * t["max_apex_speed_error_rel"])
        expect(label + " impacts", cells[5], t["energy_lost"])
        m = re.match(r"(\d+) N m(?: \(([a-z_]+), last step\))?", cells[6])
        _, peak = peak_torque(r)
        if not m:
            fail("%s: peak torque cell %r" % (label, cells[6]))
            continue
        expect(label + " peak torque", m.group(1), peak)
        if m.group(2):  # the peak is the named joint's, in the last step
            last = max(r["steps"][-1]["torques"], key=lambda x: x["peak"])
            if m.group(2) != last["joint"] or last["peak"] != peak:
                fail("%s: README puts the peak at joint %s in the last step, the report at %s" %
                     (label, m.group(2), last["joint"]))


def check_prose(readme, data):
    """The 3-link's accuracies in the Full-body tracking section: maxima over its three cases."""
    m = re.search(r"track in MuJoCo to\s+(\S+) % of l0 in foothold, (\S+) % in apex height and (\S+) % in speed",
                  readme)
    n = re.search(r"in the internal simulator\s+\(rigid contact[^)]*\) to (\S+) of l0, (\S+) and\s+(\S+)\.", readme)
    if not m or not n:
        fail("README: the 3-link accuracy sentences are not found")
        return
    keys = ["max_foothold_error_rel_l0", "max_apex_height_error_rel", "max_apex_speed_error_rel"]
    cases = ["tamaddoni3_flat", "tamaddoni3_rough", "tamaddoni3_water"]
    for i, k in enumerate(keys):
        expect("3-link MuJoCo " + k, m.group(i + 1), 100 * max(report(data, c, "MuJoCo")["totals"][k] for c in cases))
        expect("3-link internal " + k, n.group(i + 1), max(report(data, c, "internal")["totals"][k] for c in cases))


def find(readme, pattern, what):
    m = re.search(pattern, re.sub(r"\s+", " ", readme))
    if not m:
        fail("README: %s not found (%r)" % (what, pattern))
    return m


def check_more_prose(readme, data):
    """Figures in the prose of the biped's paragraphs and the case-by-case notes."""
    biped = [report(data, c, "internal") for c in ("garofalo5_flat", "garofalo5_rough", "garofalo5_water")]
    m = find(readme, r"the impact takes (\S+)-(\S+) J per step", "biped impacts")
    if m:
        e = [s["impact_energy"] for r in biped for s in r["steps"]]
        expect("biped least impact J", m.group(1), min(e))
        expect("biped largest impact J", m.group(2), max(e))
    m = find(readme, r"the peaks \(up to (\S+) kN m at the steepest, last touch-downs, (\d+)-(\d+) N m otherwise\)",
             "biped peaks")
    if m:
        last = [max(t["peak"] for t in r["steps"][-1]["torques"]) for r in biped]
        other = [max(t["peak"] for t in s["torques"]) for r in biped for s in r["steps"][:-1]]
        expect("biped largest peak kN m", m.group(1), max(last) / 1e3)
        if min(last) <= max(other):
            fail("biped: a step before the last has a larger peak than a last step")
        expect("biped least other peak", m.group(2), min(other))
        expect("biped largest other peak", m.group(3), max(other))


def campaign(data, name):
    return json.load(open(os.path.join(data, "campaigns", "results", name + ".summary.json")))


def per_roughness(summary):
    """{roughness: (runs, successes, plans stopped short)} over the summary's families."""
    out = {}
    for row in summary["robots"][0]["rows"]:
        r = out.setdefault(row["roughness"], [0, 0, 0])
        r[0] += row["runs"]
        r[1] += row["successes"]
        r[2] += row["plan"].get("partial", 0)
    return out


def check_campaign_table(readme, data):
    """The campaigns' table: counts and rates of the stored summaries (scripts/run-campaigns.sh)."""
    rows = table_after(readme, r"^\| robot, run length \| roughness \| target \| succeed")
    names = {"3-link, 25 hops": "tamaddoni3", "3-link, 14-16 hops, variable take-off": "tamaddoni3_variable",
             "3-link, 7 hops": "tamaddoni3_short", "biped, 23 steps": "garofalo5",
             "biped, 4-5 steps": "garofalo5_short", "4-link, 21 hops": "guo4"}
    if sorted(c[0] for c in rows) != sorted(names):
        fail("campaign table: rows %s, expected %s" % ([c[0] for c in rows], sorted(names)))
        return
    for cells in rows:
        name = names[cells[0]]
        s = campaign(data, name)
        if s["finished"] != s["runs"]:
            fail("campaign %s: the stored summary is unfinished" % name)
        m = re.match(r"(\d+) of (\d+)", cells[3])
        if not m or (int(m.group(1)), int(m.group(2))) != (s["successes"], s["runs"]):
            fail("campaign %s: README %r, summary %d of %d" % (name, cells[3], s["successes"], s["runs"]))
        r = re.search(r"\(replanning: (\d+)(?: of (\d+))?\)", cells[3])
        if r:
            rs = campaign(data, name + "_replan")
            if int(r.group(1)) != rs["successes"] or (r.group(2) and int(r.group(2)) != rs["runs"]):
                fail("campaign %s_replan: README %s, summary %d of %d" % (name, r.group(0), rs["successes"], rs["runs"]))
        # Failure counts the "what fails first" cell names: "REASON-WORDS in N runs" / "(N runs)".
        totals = {}
        for row in s["robots"][0]["rows"]:
            for k, v in row["failures"].items():
                totals[k] = totals.get(k, 0) + v
        for words, reason in (("the controller gives up in", "controller"), ("apex heights (", "apex_height_error"),
                              ("footholds (", "foothold_error")):
            m = re.search(re.escape(words) + r" ?(\d+) runs?\b", cells[4])
            if m and int(m.group(1)) != totals.get(reason, 0):
                fail("campaign %s: README %r, summary %d" % (name, m.group(0), totals.get(reason, 0)))
        m = re.search(r"replanning ends short of the goal in (\d+) runs", cells[4])
        if m:
            rs = campaign(data, name + "_replan")
            n = sum(row["failures"].get("goal_not_reached", 0) for row in rs["robots"][0]["rows"])
            if int(m.group(1)) != n:
                fail("campaign %s_replan: README %r, summary %d" % (name, m.group(0), n))
        m = re.search(r"\((\d+) runs at (\d+) (mm|cm)\)", cells[4])
        if m:
            k = float(m.group(2)) * (1e-3 if m.group(3) == "mm" else 1e-2)
            n = sum(sum(row["failures"].values()) for row in s["robots"][0]["rows"] if abs(row["roughness"] - k) < 1e-9)
            if int(m.group(1)) != n:
                fail("campaign %s: README %r, summary %d failed runs" % (name, m.group(0), n))
        m = re.search(r"first failing step's median (\d+) (or|to) (\d+)", cells[4])
        if m:
            medians = {row["first_failing_step"]["p50"] for row in s["robots"][0]["rows"]}
            lo, hi = float(m.group(1)), float(m.group(3))
            allowed = {lo, hi} if m.group(2) == "or" else {float(k) for k in range(int(lo), int(hi) + 1)}
            if not medians <= allowed or (m.group(2) == "to" and not {lo, hi} <= medians):
                fail("campaign %s: README %r, summary medians %s" % (name, m.group(0), sorted(medians)))
        rates = re.search(r": ((?:\d+ %, )*\d+ %)$", cells[3])
        by = per_roughness(s)
        if rates:
            printed = [x.strip().rstrip(" %") for x in rates.group(1).split(",")]
            actual = [100.0 * by[k][1] / by[k][0] for k in sorted(by)]
            if len(printed) != len(actual):
                fail("campaign %s: %d rates printed, %d roughnesses" % (name, len(printed), len(actual)))
            for p, a in zip(printed, actual):
                expect("campaign %s rate %%" % name, p, a, integer_zeros_significant=True)
        short = re.search(r"at (\d+) (mm|cm) (\d+) of (\d+) plans stop short", cells[4])
        if short:
            k = float(short.group(1)) * (1e-3 if short.group(2) == "mm" else 1e-2)
            hit = [v for r_, v in by.items() if abs(r_ - k) < 1e-9]
            if not hit or (hit[0][2], hit[0][0]) != (int(short.group(3)), int(short.group(4))):
                fail("campaign %s: README %r, summary %s" % (name, short.group(0), hit))
        clear = re.search(r"riser_clearance` of (\S+) lifts it to (\d+) of (\d+)", cells[4])
        if clear:
            cs = campaign(data, name + "_clearance")
            ratio = json.load(open(os.path.join(data, "campaigns", name + "_clearance.json")))["robots"][0]["planner"]["riser_clearance"]
            if (float(clear.group(1)), int(clear.group(2)), int(clear.group(3))) != (ratio, cs["successes"], cs["runs"]):
                fail("campaign %s_clearance: README %r, the campaign's ratio %g and summary %d of %d" %
                     (name, clear.group(0), ratio, cs["successes"], cs["runs"]))
        margin = re.search(r"foothold_margin` changes little \((\d+) of (\d+) against (\d+)\)", cells[4])
        if margin:
            ms = campaign(data, name + "_margin")
            got = (int(margin.group(1)), int(margin.group(2)), int(margin.group(3)))
            if got != (ms["successes"], ms["runs"], s["successes"]) or ms["runs"] != s["runs"]:
                fail("campaign %s_margin: README %r, summaries %d of %d against %d of %d" %
                     (name, margin.group(0), ms["successes"], ms["runs"], s["successes"], s["runs"]))


def envelope_row(data, name):
    """The README's row for a stored envelope, formatted from the file."""
    e = json.load(open(os.path.join(data, "envelopes", name + ".envelope.json")))
    cells = e["cells"]
    feasible = sum(c["outcome"] != "infeasible" for c in cells)
    tracked = sum(c["outcome"] == "success" for c in cells)
    m = e["measured"]
    l0 = json.load(open(os.path.join(data, "models", name + ".json")))["slip"]["l0"]

    def rng(v, scale, fmt, unit, sep="-"):
        if v is None:
            return "none"
        return (fmt % (scale * v[0])) + sep + (fmt % (scale * v[1])) + unit

    return [name, "%d (%d, %d)" % (len(cells), feasible, tracked),
            rng(m["alpha_td"], 180 / math.pi, "%.0f", " deg"),
            rng(m["l_to"], 1 / l0, "%.2f", " l0"),
            rng(m["apex_height"], 1, "%.2f", " m"),
            rng(m["speed"], 1, "%.2f", " m/s"),
            rng(m["step_height"], 1e3, "%.0f", " mm", " to "),
            rng(m["step_length"], 1, "%.3f", " m")]


def check_envelope_table(readme, data):
    """The planning envelopes' table: every cell formatted from the stored envelope files."""
    rows = table_after(readme, r"^\| robot \| cells \(feasible, tracked\) \| touch-down angle")
    if len(rows) != 3:
        fail("envelope table: %d rows, expected 3" % len(rows))
    for cells in rows:
        want = envelope_row(data, cells[0])
        if cells[:len(want)] != want:
            fail("envelope table %s: README %s, the stored envelope gives %s" % (cells[0], cells[:len(want)], want))


def fmt(v, digits=2):
    """A number as the README prints it: `digits` significant digits, integers from 100 up."""
    if v is None:
        return "-"
    if abs(v) >= 100:
        return "%d" % round(v)
    return "%.*g" % (digits, v)


def print_tables(data):
    """The case-by-case and running-biped tables as they should read (to paste into the README)."""
    cases = ["tamaddoni3_flat", "tamaddoni3_rough", "tamaddoni3_water", "guo4_flat", "guo4_rough", "guo4_water",
             "garofalo5_flat", "garofalo5_rough", "garofalo5_water"]
    for case in cases:
        plan = json.load(open(os.path.join(data, "regression", case + ".plan.json")))
        for engine in ("MuJoCo", "internal"):
            r = report(data, case, engine)
            run = steps_run(r)
            t = r["totals"]
            kind, peak = peak_torque(r)
            zmp = [x["zmp_margin"] for x in run if x["zmp_margin"] is not None]
            print("| %s | %s | %s (%d of %d) | %s | %s | %s | %s | %s | %s | %s |" % (
                case, engine, r["status"], len(run), len(plan["steps"]), fmt(t["max_foothold_error_rel_l0"]),
                fmt(t["max_apex_height_error_rel"]), fmt(t["max_apex_speed_error_rel"]),
                ("%s N m" % fmt(peak, 3)) if kind == "Nm" else ("%.2f of the limit" % peak),
                fmt(min(x["min_normal_force"] for x in run), 3), fmt(min(zmp)) if zmp else "-", fmt(t["duration"], 3)))
    print()
    for case in cases[6:]:
        r = report(data, case, "internal")
        t = r["totals"]
        _, peak = peak_torque(r)
        last = max(r["steps"][-1]["torques"], key=lambda x: x["peak"])
        where = " (%s, last step)" % last["joint"] if last["peak"] == peak else ""
        print("| %s | %d | < 1e-12 | %.2f %% | %.2f %% | %.1f | %d N m%s |" % (
            case, len(r["steps"]), 100 * t["max_apex_height_error_rel"], 100 * t["max_apex_speed_error_rel"],
            t["energy_lost"], round(peak), where))


CAMPAIGNS = ["tamaddoni3", "tamaddoni3_replan", "tamaddoni3_variable", "tamaddoni3_variable_replan", "tamaddoni3_short", "tamaddoni3_short_replan", "tamaddoni3_short_margin",
             "tamaddoni3_short_clearance", "garofalo5", "garofalo5_replan", "garofalo5_short", "guo4"]


def campaign_rows(data):
    """data/campaigns/README.md's measured table, one row per campaign and roughness, from the
    stored summaries (families summed)."""
    out = []
    for name in CAMPAIGNS:
        s = campaign(data, name)
        by = {}
        for row in s["robots"][0]["rows"]:
            r = by.setdefault(row["roughness"], {"runs": 0, "successes": 0, "reached": 0, "failures": {}})
            r["runs"] += row["runs"]
            r["successes"] += row["successes"]
            r["reached"] += row["plan"].get("reached", 0)
            for k, v in row["failures"].items():
                r["failures"][k] = r["failures"].get(k, 0) + v
        for rough in sorted(by):
            r = by[rough]
            top = sorted(r["failures"].items(), key=lambda kv: (-kv[1], kv[0]))[:3]
            what = ", ".join("%s (%d)" % kv for kv in top) if top else "-"
            rtext = ("%g mm" % (rough * 1e3)) if rough < 0.01 - 1e-12 or "tamaddoni3" in name or "guo4" in name else ("%g cm" % (rough * 1e2))
            out.append("| `%s` | %s | %d | %d | %d | %s |" % (name, rtext, r["runs"], r["successes"], r["reached"], what))
    return out


def check_campaign_readme(data):
    """data/campaigns/README.md's measured table must be what the summaries say."""
    text = open(os.path.join(data, "campaigns", "README.md")).read()
    want = campaign_rows(data)
    have = [l for l in text.splitlines() if re.match(r"^\| `[a-z0-9_]+` \| [\d.]+ (mm|cm) \|", l)]
    if have != want:
        for h, w in zip(have + [""] * len(want), want + [""] * len(have)):
            if h != w:
                fail("data/campaigns/README.md: row %r, the summaries give %r" % (h, w))
                break


def sci(v):
    """data/regression/README.md's style: 2 significant digits, "1.1e-3" below 0.1."""
    if v >= 0.1:
        return "%.2g" % v
    m, e = ("%.1e" % v).split("e")
    return "%se%d" % (m, int(e))


def regression_rows(data):
    """data/regression/README.md's table (status, steps and maxima of both engines), from the
    stored reports; the terrain column is the README's own."""
    out = {}
    for case in ["tamaddoni3_flat", "tamaddoni3_rough", "tamaddoni3_water", "guo4_flat", "guo4_rough", "guo4_water",
                 "garofalo5_flat", "garofalo5_rough", "garofalo5_water"]:
        mj, it = report(data, case, "MuJoCo"), report(data, case, "internal")
        plan = json.load(open(os.path.join(data, "regression", case + ".plan.json")))

        def status(r):
            return "failed at step %d" % (len(r["steps"]) - 1) if r["status"] == "failed" else r["status"]
        cols = [str(len(plan["steps"])), status(mj), status(it)]
        for k in ("max_foothold_error_rel_l0", "max_apex_height_error_rel", "max_apex_speed_error_rel"):
            cols.append("%s / %s" % (sci(mj["totals"][k]), sci(it["totals"][k])))
        out[case] = cols
    return out


def check_regression_readme(data):
    text = open(os.path.join(data, "regression", "README.md")).read()
    want = regression_rows(data)
    for case, cols in want.items():
        m = re.search(r"^\| %s \| [^|]* \| (.*) \|$" % re.escape(case), text, re.M)
        if not m:
            fail("data/regression/README.md: no row for %s" % case)
            continue
        have = [c.strip() for c in m.group(1).split("|")]
        if have != cols:
            fail("data/regression/README.md %s: %s, the reports give %s" % (case, have, cols))


def check_envelope_readme(data):
    """The counts data/envelopes/README.md states, robot by robot, against the stored cells."""
    text = re.sub(r"\s+", " ", open(os.path.join(data, "envelopes", "README.md")).read())
    for name in ("tamaddoni3", "garofalo5", "guo4"):
        cells = json.load(open(os.path.join(data, "envelopes", name + ".envelope.json")))["cells"]
        start = text.find("- **%s**" % name)
        if start < 0:
            fail("data/envelopes/README.md: no paragraph for %s" % name)
            continue
        end = min([i for i in (text.find("- **", start + 4),) if i > 0] + [len(text)])
        para = text[start:end]
        m = re.search(r"\((\d+) cells:", para)
        if not m or int(m.group(1)) != len(cells):
            fail("data/envelopes/README.md %s: cell count %s, the envelope has %d" % (name, m and m.group(1), len(cells)))
        checked = 0
        for deg, good, feasible in re.findall(r"(\d+) deg: (\d+) of (\d+) track", para):
            at = [c for c in cells if round(math.degrees(c["alpha_td"]), 6) == float(deg) and c["outcome"] != "infeasible"]
            if (int(good), int(feasible)) != (sum(c["outcome"] == "success" for c in at), len(at)):
                fail("data/envelopes/README.md %s at %s deg: %s of %s, the cells give %d of %d" %
                     (name, deg, good, feasible, sum(c["outcome"] == "success" for c in at), len(at)))
            checked += 1
        m = re.search(r"At (\S+) m \(6 mm above l0\) (\d+) of (\d+) feasible cells track", para)
        if m:
            at = [c for c in cells if c["apex_height"] == float(m.group(1)) and c["outcome"] != "infeasible"]
            if (int(m.group(2)), int(m.group(3))) != (sum(c["outcome"] == "success" for c in at), len(at)):
                fail("data/envelopes/README.md %s at apex %s m: %s" % (name, m.group(1), m.group(0)))
            checked += 1
        m = re.search(r"(\d+) of its (\d+) failures are the controller giving up, (\d+) the plant's", para)
        if m:
            at = [c for c in cells if round(math.degrees(c["alpha_td"]), 6) == 81.0 and c["outcome"] not in ("success", "infeasible")]
            got = (sum(c["outcome"] == "controller" for c in at), len(at), sum(c["outcome"].startswith("fault:") for c in at))
            if (int(m.group(1)), int(m.group(2)), int(m.group(3))) != got:
                fail("data/envelopes/README.md %s at 81 deg: %r, the cells give %s" % (name, m.group(0), got))
            checked += 1
        m = re.search(r"land (\S+)-(\S+) % of l0 off \((\d+) cells\) or miss their apex heights by (\d+)-(\d+) % \((\d+) cells", para)
        if m:
            fh = [c["foothold_error"] for c in cells if c["outcome"] == "foothold_error"]
            ah = [c["apex_height_error"] for c in cells if c["outcome"] == "apex_height_error"]
            expect(name + " envelope foothold min %", m.group(1), 100 * min(fh))
            expect(name + " envelope foothold max %", m.group(2), 100 * max(fh))
            expect(name + " envelope apex min %", m.group(4), 100 * min(ah))
            expect(name + " envelope apex max %", m.group(5), 100 * max(ah))
            if (int(m.group(3)), int(m.group(6))) != (len(fh), len(ah)):
                fail("data/envelopes/README.md %s: %s and %s cells, the envelope has %d and %d" %
                     (name, m.group(3), m.group(6), len(fh), len(ah)))
            checked += 1
        if checked == 0:
            fail("data/envelopes/README.md %s: no figure of its paragraph was found to check" % name)


def main():
    if sys.argv[1] == "--print-regression":
        for case, cols in regression_rows(sys.argv[2]).items():
            print("| %s | ... | %s |" % (case, " | ".join(cols)))
        return 0
    if sys.argv[1] == "--print-campaigns":
        print("\n".join(campaign_rows(sys.argv[2])))
        return 0
    if sys.argv[1] == "--print":
        print_tables(sys.argv[2])
        return 0
    readme = open(sys.argv[1]).read()
    data = sys.argv[2]
    check_case_table(readme, data)
    check_biped_table(readme, data)
    check_prose(readme, data)
    check_more_prose(readme, data)
    check_campaign_table(readme, data)
    check_envelope_table(readme, data)
    check_campaign_readme(data)
    check_regression_readme(data)
    check_envelope_readme(data)
    for f in failures:
        print("FAIL:", f)
    print("check_readme_tables: %s (%d failures)" % ("PASS" if not failures else "FAIL", len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
