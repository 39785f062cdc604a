"""``gearbox-sim bench`` of an earlier commit and of this tree, side by side in one run.

Run (after ``bash scripts/setup.sh``, from the repository root)::

    source scripts/env.sh
    python benchmarks/bench_before_after.py                    # before = d41b326 (before issue 8)
    python benchmarks/bench_before_after.py --before main --rounds 3 --duration 5

The earlier commit's package is extracted with ``git archive`` into a temporary
directory (the repository is not touched). Each round runs ``python -m
gearbox_sim_ros.cli bench --json`` once from each tree, in alternating order,
so that the shared machine's load falls on both alike; the table gives each
figure's median over the rounds for before and after and the ratio
after / before (for speeds higher is better, for times lower). The cases are
those of ``gearbox-sim bench``: the paper's default case (healthy), the
paper's spall and a 60 deg crack. It prints figures; it asserts nothing.
"""

from __future__ import annotations

import argparse
import io
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

FIGURES = (
    ("real_time_factor", "healthy", "real-time factor, paper's default case", "x"),
    ("real_time_factor", "spalled", "real-time factor, paper's spall", "x"),
    ("real_time_factor", "cracked", "real-time factor, 60 deg crack", "x"),
    ("reference", "ours_real_time_factor", "real-time factor, 20 ms from a start", "x"),
    ("reference", "max_relative_te_deviation", "TE deviation from solve_ivp", ""),
    ("stiffness_rebuild", "median_ms", "stiffness table rebuild, median", "ms"),
    ("start", "first_start_s", "start to first chunk, compiling", "s"),
    ("start", "second_start_s", "start to first chunk, cached", "s"),
)


def extract(commit: str, into: Path) -> Path:
    """The package of ``commit`` (git archive of gearbox_sim_ros/) under ``into``."""
    data = subprocess.run(
        ["git", "-C", str(REPO), "archive", "--format=tar", commit, "gearbox_sim_ros"],
        check=True, capture_output=True,
    ).stdout  # fmt: skip
    with tarfile.open(fileobj=io.BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into


def bench(tree: Path, duration: float) -> dict:
    # -m puts the working directory first on sys.path: run each from its own tree
    env = {**os.environ, "PYTHONPATH": str(tree)}
    out = subprocess.run(
        [sys.executable, "-m", "gearbox_sim_ros.cli", "bench", "--json", "--duration",
         str(duration)],
        cwd=tree, env=env, check=True, capture_output=True, text=True,
    ).stdout  # fmt: skip
    return json.loads(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", default="d41b326", help="commit to compare with")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--duration", type=float, default=5.0, help="simulated s per case")
    args = parser.parse_args()
    runs: dict[str, list[dict]] = {"before": [], "after": []}
    with tempfile.TemporaryDirectory() as tmp:
        trees = {"before": extract(args.before, Path(tmp)), "after": REPO}
        for i in range(args.rounds):
            order = ("before", "after") if i % 2 == 0 else ("after", "before")
            for which in order:
                runs[which].append(bench(trees[which], args.duration))
                print(f"round {i + 1}/{args.rounds}: {which} done", file=sys.stderr)
    print(f"gearbox-sim bench, before = {args.before}, after = this tree; "
          f"median of {args.rounds} alternating rounds")  # fmt: skip
    print(f"  {'figure':42s} {'before':>12s} {'after':>12s} {'after/before':>13s}")
    for section, key, label, unit in FIGURES:
        before = statistics.median(r[section][key] for r in runs["before"])
        after = statistics.median(r[section][key] for r in runs["after"])
        print(f"  {label:42s} {before:11.4g}{unit:1s} {after:11.4g}{unit:1s} "
              f"{after / before:13.3f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
