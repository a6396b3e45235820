"""Execution campaigns (``slipstep.campaign/1``) from Python, on this machine's threads or
spread over a Dask distributed cluster.

A campaign is many independent runs (generate a terrain, plan for the robot's model, execute
the plan, judge it); each finished run is one ``slipstep.campaign_run/1`` line in
``OUT/runs.jsonl`` and the summary (``summary.json``, ``.csv``, ``.svg``) is computed from the
lines alone. Both ways of running here write exactly what ``slipstep campaign`` writes: the
lines are the C++ library's text (every field but ``timing`` a function of the campaign and
the run), appended one whole line at a time as runs finish, so a campaign stopped anywhere is
resumed by running it again (the runs already in OUT are skipped), by either way or by the CLI.

- :func:`run` submits one Dask task per run. Without ``client`` it starts a ``LocalCluster``
  sized to the machine (one single-threaded worker process per core) and closes it at the end;
  with a ``distributed.Client`` it uses that cluster. A task that raises becomes the run's line
  with failure stage ``error`` and the exception in its detail (the worker goes on with other
  tasks); a task whose worker dies is rescheduled by the scheduler on another worker (Dask's
  ``distributed.scheduler.allowed-failures`` times); when Dask gives up on it (KilledWorker) it
  is submitted once more, and recorded as an error like a raise if that fails too.
- :func:`run_threads` is the contract's ``campaign`` method: the C++ runner on ``jobs`` threads.

From a shell: ``python3 -m slipstep.campaign CAMPAIGN.json --out DIR [--scheduler tcp://host:port]``
(``--help`` for the rest).

Workers read the campaign's model and gait files by the paths the campaign names (resolved
against the campaign file's folder): on a cluster of several machines those paths must reach
the same files (a shared file system, or the same install). A worker that read different files
writes a different digest; its lines are refused and recorded as errors naming the digests.
"""

import json
import os
import pathlib
import sys
import time

from . import _slipstep

__all__ = ["run", "run_threads", "run_case", "read_runs", "local_cluster"]


def _campaign_text(spec, base_dir):
    """(document text, base folder) of a campaign given as a path or a dict."""
    if isinstance(spec, (str, os.PathLike)):
        path = pathlib.Path(spec)
        try:
            text = path.read_text()
        except OSError as e:
            from .errors import FieldError
            raise FieldError(f"campaign: {path}: {e.strerror}", "campaign", f"{path}: {e.strerror}") from None
        return text, str(path.parent) if base_dir is None else str(base_dir)
    return json.dumps(spec, allow_nan=False), "" if base_dir is None else str(base_dir)


def local_cluster(n_workers=None):
    """A ``distributed.LocalCluster`` for campaigns: ``n_workers`` single-threaded worker
    processes (default one per core), no dashboard, and each worker sent one run at a time
    (``worker-saturation`` 1.0: a run queued on a worker that dies would be counted against
    that death, though it never started)."""
    import dask
    import distributed

    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        return distributed.LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                                        processes=True, dashboard_address=None)


def run_case(campaign_text, base_dir, index):
    """One run of a campaign (the task every worker runs): its line's JSON text."""
    return _slipstep.campaign_run(campaign_text, base_dir, index)


def read_runs(out):
    """Every run line in OUT's runs files, as dicts (the files in name order, lines in order)."""
    lines = []
    for path in sorted(pathlib.Path(out).glob("runs*.jsonl")):
        with open(path) as f:
            lines.extend(json.loads(line) for line in f if line.strip())
    return lines


def _check_line(text, expected_id, digest):
    """Why a worker's answer is not this run's line ("" when it is)."""
    try:
        line = json.loads(text)
    except (TypeError, ValueError) as e:
        return f"the task returned no run line ({e})"
    if not isinstance(line, dict) or line.get("run") != expected_id:
        return "the task returned the line of another run"
    if line.get("digest") != digest:
        return (f"the worker read other campaign files (digest {line.get('digest')}, the driver's {digest}): "
                "every worker must see the campaign's model and gait files")
    return ""


def run(spec, out=None, *, client=None, shard=None, base_dir=None, task=None, progress=None):
    """Runs the campaign ``spec`` (a path or a dict) on Dask; returns ``{"outcome", "summary"}``.

    ``out`` is the folder of the runs files and the summary (default ``out/campaigns/NAME``);
    ``shard`` an ``"i/N"`` string (the runs whose position modulo N is i); ``base_dir`` the folder
    a dict's relative model paths resolve against (default: the working directory; a path's
    own folder). ``task`` replaces :func:`run_case` as the function each task calls (same
    arguments, returns the line text), e.g. to wrap it with logging. ``progress``, if given, is
    called after each finished run as ``progress(done, total, successes)``.

    The outcome has the fields of ``slipstep campaign``'s: ``in_shard``, ``skipped``, ``ran``,
    ``successes``, ``stopped``, ``wall_s``; plus ``workers``, the cluster's worker count. A
    KeyboardInterrupt cancels the tasks not yet finished and is raised again; the lines written
    so far are kept.
    """
    import distributed

    t0 = time.monotonic()
    text, base = _campaign_text(spec, base_dir)
    todo = _slipstep.campaign_todo(text, base, "" if out is None else str(out), "" if shard is None else str(shard))
    out = todo["out"]
    fn = task or run_case
    own_cluster = client is None
    cluster = None
    if own_cluster:
        cluster = local_cluster()
        client = distributed.Client(cluster)
    ran = successes = 0
    stopped = False
    try:
        workers = len(client.scheduler_info().get("workers", {}))
        futures = {}
        lost = set()  # runs resubmitted once after their workers died

        def submit(index, run_id):
            f = client.submit(fn, text, base, index, pure=False, key=f"slipstep-run-{run_id}-{os.urandom(4).hex()}")
            futures[f] = (index, run_id)
            return f

        for index, run_id in todo["runs"]:
            submit(index, run_id)
        total = todo["in_shard"]
        with open(todo["runs_file"], "a") as runs:
            try:
                pending = distributed.as_completed(list(futures))
                for f in pending:
                    index, run_id = futures.pop(f)
                    try:
                        line = f.result()
                        why = _check_line(line, run_id, todo["digest"])
                    except distributed.KilledWorker as e:
                        # Dask gave up after worker deaths while it ran; a run that was only beside
                        # the one that killed them gets one more try, the killer is recorded.
                        if index not in lost:
                            lost.add(index)
                            pending.add(submit(index, run_id))
                            continue
                        line, why = None, f"the task raised {type(e).__name__}: {e}"
                    except Exception as e:  # the task raised
                        line, why = None, f"the task raised {type(e).__name__}: {e}"
                    if why:
                        line = _slipstep.campaign_error_line(text, base, index, why)
                    runs.write(line + "\n")  # one whole line, flushed: a kill loses only runs in progress
                    runs.flush()
                    ran += 1
                    successes += 1 if json.loads(line).get("success") else 0
                    if progress:
                        progress(todo["skipped"] + ran, total, successes)
            except KeyboardInterrupt:
                stopped = True
                client.cancel(list(futures))
                raise
    finally:
        if own_cluster:
            client.close()
            cluster.close()
        if stopped:
            _slipstep.campaign_summary(text, base, str(out))
    summary = json.loads(_slipstep.campaign_summary(text, base, str(out)))
    outcome = {"in_shard": todo["in_shard"], "skipped": todo["skipped"], "ran": ran, "successes": successes,
               "stopped": False, "wall_s": time.monotonic() - t0, "workers": workers}
    return {"outcome": outcome, "summary": summary}


def run_threads(spec, out=None, *, jobs=1, shard=None):
    """The contract's ``campaign`` method: the C++ runner on ``jobs`` threads of this process
    (as ``slipstep campaign --jobs``). ``spec`` is a path or a dict; returns ``{"outcome",
    "summary"}``. Ctrl-C stops it: the running runs are dropped (a rerun redoes them)."""
    params = {"campaign_file": str(spec)} if isinstance(spec, (str, os.PathLike)) else {"campaign": spec}
    if out is not None:
        params["out"] = str(out)
    params["jobs"] = jobs
    if shard is not None:
        params["shard"] = str(shard)
    return json.loads(_slipstep.campaign_threads_json(json.dumps(params, allow_nan=False)))


def main(argv=None):
    import argparse

    p = argparse.ArgumentParser(
        prog="python3 -m slipstep.campaign",
        description="Run an execution campaign (slipstep.campaign/1) as Dask tasks, one per run, writing "
                    "OUT/runs.jsonl and OUT/summary.{json,csv,svg} as `slipstep campaign` does (resumable: "
                    "runs already in OUT are skipped).",
        epilog="Exit codes: 0 every run of the shard is in a runs file; 1 stopped (Ctrl-C) before the end: "
               "the finished runs are kept; 2 bad usage or bad input (the message names the field and the rule).")
    p.add_argument("campaign", help="campaign JSON file (slipstep.campaign/1)")
    p.add_argument("--out", help="folder of the runs files and the summary (default: out/campaigns/NAME)")
    p.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:port); "
                                       "default: a LocalCluster with one worker process per core")
    p.add_argument("--workers", type=int, help="workers of the LocalCluster (default: one per core)")
    p.add_argument("--shard", help="run only shard i of N (i/N)")
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    a = p.parse_args(argv)
    if a.workers is not None and (a.scheduler or a.workers < 1):
        p.error("--workers: must be at least 1, and only without --scheduler")

    import distributed
    from .errors import FieldError

    def show(done, total, successes):
        if not a.quiet:
            print(f"\r{done}/{total} runs, {successes} successes", end="", file=sys.stderr, flush=True)

    client = cluster = None
    try:
        if a.scheduler:
            client = distributed.Client(a.scheduler)
        elif a.workers:
            cluster = local_cluster(a.workers)
            client = distributed.Client(cluster)
        result = run(a.campaign, a.out, client=client, shard=a.shard, progress=show)
    except FieldError as e:
        print(f"\npython3 -m slipstep.campaign: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nstopped: the finished runs are kept; run again to go on", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if not a.quiet:
        print(file=sys.stderr)
    json.dump(result, sys.stdout, indent=1)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
