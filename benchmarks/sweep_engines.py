"""Sweep throughput: the local process pool against Dask distributed (prints; not a test).

Runs the same cases on both engines, alternately (local, dask, local, dask,
...) so that the shared machine's load changes hit both alike, and prints
simulated seconds per wall-clock second for each:

* ``local``: ``run_sweep`` with the process pool (workers spawned per sweep);
* ``dask``: ``run_sweep --engine dask`` with its own LocalCluster (started and
  stopped per sweep, as ``gearbox-sim sweep --engine dask`` does);
* ``dask, running cluster``: the same cases on a LocalCluster started before
  the clock starts (what ``--scheduler ADDRESS`` sees).

Every figure includes the workers' start (interpreter, imports, numba cache
load) except the cluster's own start in the third. The engine overhead is the
median wall time over the median local one, minus one.

Usage: ``python benchmarks/sweep_engines.py [--cases 4] [--case-duration 10] [--repeat 2]``
"""

from __future__ import annotations

import argparse
import logging
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from gearbox_sim_ros.recording.dask_engine import DaskEngine
from gearbox_sim_ros.recording.sweep import Case, run_sweep


def cases(n: int) -> list[Case]:
    """Healthy, spalled and cracked cases in turn (their cost differs a little)."""
    kinds = [{}, {"spall_width_mm": 20.0}, {"crack_angle_deg": 60.0}]
    return [Case(f"{i:03d}", dict(kinds[i % 3])) for i in range(n)]


def timed(
    out: Path, todo: list[Case], duration: float, engine: object | None
) -> tuple[float, float]:
    """(wall s, share of 2 workers' wall time spent inside the cases)."""
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    result = run_sweep(out, todo, duration, workers=2, progress=False, engine=engine)
    wall = time.perf_counter() - start
    if result.failed:
        raise RuntimeError(f"cases failed: {result.failed}")
    busy = sum(e["elapsed_s"] for e in result.entries) / (2 * wall)
    return wall, busy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=4)
    parser.add_argument("--case-duration", type=float, default=10.0, help="s of signal per case")
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    from distributed import LocalCluster

    todo = cases(args.cases)
    simulated = args.cases * args.case_duration
    walls: dict[str, list[tuple[float, float]]] = {
        "local": [], "dask": [], "dask, running cluster": []
    }  # fmt: skip
    with tempfile.TemporaryDirectory(prefix="gearbox_engines_") as tmp:
        root = Path(tmp)
        timed(root / "warm", todo[:1], 0.2, None)  # numba cache, imports, page cache
        for _ in range(args.repeat):
            walls["local"].append(timed(root / "local", todo, args.case_duration, None))
            walls["dask"].append(
                timed(root / "dask", todo, args.case_duration, DaskEngine(workers=2))
            )
            with LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                dashboard_address="127.0.0.1:0", silence_logs=logging.ERROR,
            ) as cluster:  # fmt: skip
                engine = DaskEngine(cluster.scheduler_address)
                walls["dask, running cluster"].append(
                    timed(root / "dask-running", todo, args.case_duration, engine)
                )
    print(
        f"{args.cases} cases x {args.case_duration:g} s of signal, 2 workers, "
        f"{args.repeat} alternating runs each (median; all runs)"
    )
    print("busy: share of the 2 workers' wall time spent inside run_case (the rest is start-up")
    print("and scheduling); the machine's load changes both engines' figures alike")
    local = statistics.median(w for w, _ in walls["local"])
    print(
        f"{'engine':24s} {'wall s':>8s} {'sim s / wall s':>15s} {'vs local':>9s} {'busy':>6s}"
        "   runs (wall s)"
    )
    for name, values in walls.items():
        wall = statistics.median(w for w, _ in values)
        busy = statistics.median(b for _, b in values)
        runs = ", ".join(f"{w:.2f}" for w, _ in values)
        print(
            f"{name:24s} {wall:8.2f} {simulated / wall:15.2f} {wall / local - 1:+9.1%} "
            f"{busy:6.0%}   {runs}"
        )


if __name__ == "__main__":
    main()
