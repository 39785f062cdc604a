"""N gearboxes live in one ``gearbox_fleet`` process: do they all keep real time?

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/fleet.py --count 16 --duration 300     # issue 14: 16 for 5 minutes
    python benchmarks/fleet.py --count 4 --duration 30       # a quick look
    python benchmarks/fleet.py --count 16 --set preview_rate=0.0   # without gearbox/preview

Starts ``gearbox_fleet --count N`` with the default parameter file (the
paper's gearbox, healthy, real time, 0.1 s chunks), lets it run
``--duration`` seconds after every gearbox is up, stops it with SIGINT and
reads its exit summary: per gearbox the chunks published, late chunks (more
than half a chunk period after the deadline), skipped chunks and the
lateness p50/p99/max over the last 10 min of chunks (the whole run up to 10
min, start-up included; counts are always the whole run). Total CPU of the
process (``/proc/<pid>/stat`` utime + stime, whole run) and the load average
of the machine (shared) are printed with them. Nothing subscribes to the
streams: this measures the publisher.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "gearbox_sim_node.yaml"
FLEET = Path(sys.executable).parent / "gearbox_fleet"
TICKS = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process (s), from /proc/<pid>/stat."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=16)
    parser.add_argument("--duration", type=float, default=300.0, help="s after start-up")
    parser.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE",
        help="a parameter for every gearbox on top of the default file (repeatable), "
        "e.g. preview_rate=0.0",
    )  # fmt: skip
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "27")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with tempfile.TemporaryDirectory(prefix="bench_fleet_") as tmp:
        summary_path = Path(tmp) / "summary.json"
        extra: list[str] = []
        if args.set:
            overrides = {}
            for item in args.set:
                name, _, text = item.partition("=")
                overrides[name] = yaml.safe_load(text)
            extra_path = Path(tmp) / "overrides.yaml"
            extra_path.write_text(yaml.safe_dump({"/**": {"ros__parameters": overrides}}))
            extra = ["--params-file", str(extra_path)]
            print(f"every gearbox also: {overrides}")
        load_start = os.getloadavg()
        launched = time.monotonic()
        proc = subprocess.Popen(
            [str(FLEET), "--count", str(args.count), "--summary", str(summary_path),
             "--ros-args", "--params-file", str(PARAMS), *extra],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert proc.stderr is not None
        for line in proc.stderr:  # the fleet says when every gearbox is running
            if "gearboxes running" in line:
                break
        else:
            raise SystemExit(f"the fleet ended before it ran: exit {proc.wait()}")
        up = time.monotonic() - launched
        cpu_up = cpu_seconds(proc.pid)
        time.sleep(args.duration)
        cpu_end = cpu_seconds(proc.pid)
        load_end = os.getloadavg()
        proc.send_signal(signal.SIGINT)
        rest = proc.stderr.read()
        code = proc.wait(timeout=120)
        if code != 0:
            raise SystemExit(f"fleet exit code {code}:\n{rest[-3000:]}")
        summary = json.loads(summary_path.read_text())

    print(f"{args.count} gearboxes in one process, {args.duration:g} s after start-up "
          f"({up:.1f} s to start them all)")  # fmt: skip
    print(f"{'gearbox':24s} {'chunks':>7s} {'late':>5s} {'skipped':>7s} {'p50 ms':>8s} "
          f"{'p99 ms':>8s} {'max ms':>8s} {'step ms':>8s}")  # fmt: skip
    for g in summary["gearboxes"]:
        print(f"{g['node']:24s} {g['chunks']:7d} {g['late_chunks']:5d} {g['skipped_chunks']:7d} "
              f"{g['lateness_p50_ms']:8.2f} {g['lateness_p99_ms']:8.2f} "
              f"{g['lateness_max_ms']:8.2f} {g['step_time_mean_ms']:8.2f}")  # fmt: skip
    late = sum(g["late_chunks"] for g in summary["gearboxes"])
    skipped = sum(g["skipped_chunks"] for g in summary["gearboxes"])
    steady = (cpu_end - cpu_up) / args.duration
    print(
        f"total: {late} late, {skipped} skipped chunks; "
        f"{'HOLDS' if late == skipped == 0 else 'DOES NOT HOLD'} real time"
    )
    print(
        f"CPU: {summary['cpu_s']:.1f} s over the whole run ({summary['wall_s']:.1f} s wall), "
        f"{steady:.2f} cores in the steady part"
    )
    print(
        f"load average (1/5/15 min) at start {load_start[0]:.2f}/{load_start[1]:.2f}/"
        f"{load_start[2]:.2f}, at end {load_end[0]:.2f}/{load_end[1]:.2f}/{load_end[2]:.2f} "
        f"on {os.cpu_count()} cores"
    )
    return 0 if late == skipped == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
