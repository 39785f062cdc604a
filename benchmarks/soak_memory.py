"""Soak: the node's resident memory while it records at real time.

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/soak_memory.py                       # 1 h, default splits
    python benchmarks/soak_memory.py --duration 3600 --compare-unsplit
    python benchmarks/soak_memory.py --duration 1800 --variants idle   # not recording
    python benchmarks/soak_memory.py --duration 900 --warmup 600   # a shorter soak

What is measured (a benchmark, not a test; it prints figures): the node is
started from its entry point with the default parameter file and
``record:=true``, and its RSS (``VmRSS`` in ``/proc/<pid>/status``) is read
every ``--interval`` seconds. Reported per node: RSS at the end of the
warm-up, at the end, the maximum, and the growth after the warm-up as the
least-squares slope (MB per hour) with the RSS change end minus warm-up.

``--compare-unsplit`` (or ``--variants split,unsplit``) runs a second node at
the same time, in its own namespace, recording one unsplit file
(``record_split_duration:=0.0``, ``record_split_size_bytes:=0``), so both
figures come from the same minutes of the same machine; ``idle`` is a node
that publishes but does not record (what the rest of the node does).

Why an unsplit recording grows: the MCAP writer (rosbags) keeps one chunk
index record per MCAP chunk in memory until the file is closed, to write the
summary section. The recorder closes a chunk every 64 KiB, so that loss on a
crash is bounded; at the default rate that is 20 chunks per second (the accel
and mesh messages each fill one), ~350 bytes each with the Python objects:
~25 MB per hour of an open file by tracemalloc (printed first), 17 MB/h of
RSS in a one-hour soak (README, Measured figures). The default split
(300 s or 1 GB, see ``bag_writer.DEFAULT_SPLIT_DURATION``) closes the file
and frees its index every 5 minutes, so RSS is flat once the first file has
been closed (allocations of the next file reuse the freed memory).

Completed split files are deleted as the soak goes (``--keep-bags`` keeps
them): an hour is ~6.7 GB of bags.
"""

from __future__ import annotations

import argparse
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from gearbox_sim_ros.ros.environment import ros_environment

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "gearbox_sim_node.yaml"
NODE = Path(sys.executable).parent / "gearbox_sim_node"


def rss_mb(pid: int) -> float:
    """Resident set size of a process (MB = 1e6 bytes), from /proc/<pid>/status."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024 / 1e6
    raise RuntimeError(f"no VmRSS for pid {pid}")


#: what each variant's node does: (records, splits)
VARIANTS = {"split": (True, True), "unsplit": (True, False), "idle": (False, False)}


def start_node(namespace: str, directory: Path, variant: str) -> subprocess.Popen:
    record, split = VARIANTS[variant]
    args = [
        str(NODE), "--ros-args", "--params-file", str(PARAMS), "-r", f"__ns:={namespace}",
        "-p", f"record:={'true' if record else 'false'}", "-p", f"record_directory:={directory}",
        "-p", f"allowed_directories:=['{directory}']",
    ]  # fmt: skip
    if record and not split:
        args += ["-p", "record_split_duration:=0.0", "-p", "record_split_size_bytes:=0"]
    return subprocess.Popen(
        args, env=ros_environment(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True
    )


def prune_completed(directory: Path) -> None:
    """Delete closed split files (the open one is still staged in .part_<k>/)."""
    for path in directory.glob("gearbox_sim_*/*.mcap"):
        path.unlink(missing_ok=True)


def writer_index_growth(seconds: float = 30.0) -> None:
    """Attribute the growth: what an unsplit BagRecorder holds per hour of the node's stream.

    Writes ``seconds`` of the default stream (three simulated steps reused, so
    only the writer is measured) and reports, with tracemalloc, the memory
    still held afterwards and the number of MCAP chunk index records rosbags
    keeps for the file's summary.
    """
    import tracemalloc

    from gearbox_sim_ros.model.config import GearboxConfig
    from gearbox_sim_ros.recording.bag_writer import BagRecorder
    from gearbox_sim_ros.session import SimulationSession

    session = SimulationSession(GearboxConfig())
    steps = [session.step() for _ in range(3)]
    with tempfile.TemporaryDirectory() as tmp:
        bag = BagRecorder(Path(tmp) / "bag")
        for pub in session.initial_publications():
            bag.write(pub, 0)
        tracemalloc.start()
        before = tracemalloc.take_snapshot()
        n = round(seconds / session.options.chunk_duration)
        for i in range(n):
            for pub in steps[i % 3]:
                bag.write(pub, int(i * session.options.chunk_duration * 1e9))
        after = tracemalloc.take_snapshot()
        tracemalloc.stop()
        chunks = len(bag._writer.storage.chunks)  # rosbags 0.11 internals, as bag_writer uses
        bag.close()
    stats = after.compare_to(before, "filename")
    held = sum(st.size_diff for st in stats)
    in_rosbags = sum(st.size_diff for st in stats if "rosbags" in st.traceback[0].filename)
    per_hour = 3600.0 / seconds
    print(
        f"writer, unsplit, {seconds:g} s of stream: {chunks} MCAP chunk index records held "
        f"({chunks / seconds:.0f}/s); Python memory held {held / 1e3:.0f} kB, "
        f"{in_rosbags / 1e3:.0f} kB of it in rosbags -> {held * per_hour / 1e6:.1f} MB per hour "
        "of an open file"
    )


def summarize(name: str, times: list[float], rss: list[float], warmup: float) -> None:
    t = np.asarray(times)
    r = np.asarray(rss)
    after = t >= warmup
    if after.sum() < 3:
        print(f"{name}: too few samples after the warm-up ({after.sum()})")
        return
    slope = np.polyfit(t[after] / 3600.0, r[after], 1)[0]
    at_warmup = r[after][0]
    print(
        f"{name}: RSS {r[0]:.1f} MB at the first sample, {at_warmup:.1f} MB at "
        f"{t[after][0]:.0f} s (end of warm-up), {r[-1]:.1f} MB at {t[-1]:.0f} s, max {r.max():.1f}"
        f" MB; after the warm-up: {r[-1] - at_warmup:+.2f} MB, slope {slope:+.2f} MB/h"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=3600.0, help="s of recording")
    parser.add_argument("--warmup", type=float, default=600.0, help="s left out of the fit")
    parser.add_argument("--interval", type=float, default=10.0, help="s between RSS samples")
    parser.add_argument("--compare-unsplit", action="store_true", help="also an unsplit node")
    parser.add_argument(
        "--variants", default="split",
        help="comma-separated nodes to run side by side: split (records, default splits), "
        "unsplit (records one file), idle (publishes, does not record); default split",
    )  # fmt: skip
    parser.add_argument("--keep-bags", action="store_true", help="do not delete split files")
    parser.add_argument("--csv", metavar="FILE", help="write the samples (t, rss per node)")
    parser.add_argument(
        "--no-attribution", action="store_true", help="skip the in-process writer measurement"
    )
    args = parser.parse_args()
    if not args.no_attribution:
        writer_index_growth()
    ros_environment()
    work = Path(tempfile.mkdtemp(prefix="gearbox_soak_"))
    variants = [v.strip() for v in args.variants.split(",") if v.strip()]
    if args.compare_unsplit and "unsplit" not in variants:
        variants.append("unsplit")
    unknown = [v for v in variants if v not in VARIANTS]
    if unknown or not variants:
        parser.error(f"--variants: unknown {unknown}; allowed {', '.join(VARIANTS)}")
    procs = {}
    for name in variants:
        directory = work / name
        directory.mkdir()
        procs[name] = (start_node(f"/soak_{name}", directory, name), directory)
    pids = [p.pid for p, _ in procs.values()]
    print(f"soak: {args.duration:g} s, bags under {work}, nodes {pids}")
    samples: dict[str, list[float]] = {name: [] for name in procs}
    times: list[float] = []
    start = time.monotonic()
    stopped = False

    def on_signal(signum: int, frame: object) -> None:
        nonlocal stopped
        stopped = True

    signal.signal(signal.SIGINT, on_signal)
    try:
        while not stopped and time.monotonic() - start < args.duration:
            time.sleep(min(args.interval, max(0.0, args.duration - (time.monotonic() - start))))
            for name, (proc, _) in procs.items():
                if proc.poll() is not None:
                    print(f"{name}: node exited with {proc.returncode}: {proc.stderr.read()}")
                    return 1
            times.append(time.monotonic() - start)
            for name, (proc, directory) in procs.items():
                samples[name].append(rss_mb(proc.pid))
                if name == "split" and not args.keep_bags:
                    prune_completed(directory)
            if len(times) % 30 == 0:
                now = ", ".join(f"{n} {s[-1]:.1f} MB" for n, s in samples.items())
                print(f"  {times[-1]:6.0f} s: {now}", flush=True)
    finally:
        for proc, _ in procs.values():
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc, _ in procs.values():
            try:
                proc.wait(timeout=60)
            except subprocess.TimeoutExpired:
                proc.kill()
    if args.csv:
        with open(args.csv, "w") as f:
            f.write("t_s," + ",".join(samples) + "\n")
            for i, t in enumerate(times):
                f.write(f"{t:.1f}," + ",".join(f"{samples[n][i]:.3f}" for n in samples) + "\n")
    for name in procs:
        summarize(name, times, samples[name], args.warmup)
    if not args.keep_bags:
        import shutil

        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
