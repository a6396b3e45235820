"""Tasks for the Dask campaign tests, importable by the cluster's worker processes (the tests
put this folder on their PYTHONPATH): the real run, wrapped with injected faults.

SLIPSTEP_TEST_MARKERS names a folder shared by the test and its workers; a marker file there
makes a fault happen once."""

import os
import pathlib

from slipstep.campaign import run_case


def raise_on_index_1(campaign, base_dir, index):
    if index == 1:
        raise RuntimeError("injected fault in run 1")
    return run_case(campaign, base_dir, index)


def die_once_on_index_2(campaign, base_dir, index):
    """The worker process running run 2 dies (no exception, no cleanup) the first time."""
    marker = pathlib.Path(os.environ["SLIPSTEP_TEST_MARKERS"]) / "died-on-2"
    if index == 2 and not marker.exists():
        marker.write_text(str(os.getpid()))
        os._exit(17)
    return run_case(campaign, base_dir, index)


def always_die_on_index_3(campaign, base_dir, index):
    """Every worker that takes run 3 dies: the scheduler gives up on it (KilledWorker)."""
    if index == 3:
        os._exit(18)
    return run_case(campaign, base_dir, index)


def note_worker(campaign, base_dir, index):
    """The real run, leaving which worker process ran it."""
    (pathlib.Path(os.environ["SLIPSTEP_TEST_MARKERS"]) / f"ran-{index}").write_text(str(os.getpid()))
    return run_case(campaign, base_dir, index)
