"""Start-up times before and after issue 14 item 3, side by side in one run.

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/startup.py                 # 3 repeats, ~3-4 min on an idle machine
    python benchmarks/startup.py --repeats 5 --before <git revision>

"Before" is the source tree of ``--before`` (default: the commit issue 14's
start-up work began from), taken with ``git archive``; "after" is this
working tree. Both run on this venv's interpreter and packages, from their own
source (``PYTHONPATH``) and their own empty kernel cache, alternately (before,
after, before, ...) so both see the same machine load. Figures (median and
min-max over the repeats, wall clock):

* ``simulate`` cached start: the whole process ``gearbox-sim simulate
  --duration 0.1`` (start, one chunk, write), kernel cached;
* node cached start: from launching ``gearbox_sim_node`` to its first
  accelerometer chunk arriving in this process (a chunk is published when
  due, so this includes its 0.1 s of real time);
* node first start after install: the same with an empty cache, "after" once
  the cache was filled as ``scripts/setup.sh`` fills it (that step's time is
  printed too, it is part of the install);
* a 30 s ``simulate``: whole process wall time and real-time factor.

Then the three figures of issue 14 item 3 for "after" against their targets
(cached start to the first chunk <= 0.8 s for ``simulate`` and the node, first
start after install <= 2 s, a 30 s ``simulate`` >= 10x real time, whole
process). ``--after-only`` measures this tree alone (half the time).

Each figure is given twice: wall clock, and the CPU time (user + system) of
the measured process, which a loaded machine inflates far less than wall
time. Both sides get their bytecode compiled first (``compileall``), as an
installed package has it; the order of the two sides alternates between
repeats. The load average is printed with the figures: the machine may be shared.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tarfile
import tempfile
import time
from collections.abc import Callable
from io import BytesIO
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "gearbox_sim_node.yaml"
#: main when issue 14's start-up work began (the last commit before it)
DEFAULT_BEFORE = "5fdd798"

CLI = "import sys; from gearbox_sim_ros.cli import main; sys.exit(main())"
NODE = "import sys; from gearbox_sim_ros.ros.shutdown import run_sim_node; sys.exit(run_sim_node())"
WARM = "import sys; from gearbox_sim_ros.model.warm_cache import main; sys.exit(main())"


def source_tree(revision: str, into: Path) -> Path:
    """The package sources of ``revision`` (``git archive``) below ``into``."""
    data = subprocess.run(
        ["git", "-C", str(REPO), "archive", revision, "gearbox_sim_ros"],
        check=True, capture_output=True,
    ).stdout  # fmt: skip
    with tarfile.open(fileobj=BytesIO(data)) as tar:
        tar.extractall(into, filter="data")
    return into


class Side:
    """One code version: its source root and its own kernel cache."""

    def __init__(self, name: str, root: Path, work: Path) -> None:
        self.name = name
        self.root = root
        self.cache = work / f"cache_{name}"
        # every process runs in the scratch directory: ``python -c`` puts its working
        # directory first on sys.path, so run from a checkout it would import that
        # checkout's package instead of this side's (both sides were "after" until
        # issue 14's second session found it)
        self.cwd = work

    def env(self) -> dict[str, str]:
        from gearbox_sim_ros.ros.environment import ros_environment

        env = dict(ros_environment())
        env["PYTHONPATH"] = str(self.root)
        env["GEARBOX_SIM_CACHE_DIR"] = str(self.cache)
        env["NUMBA_CACHE_DIR"] = str(self.cache / "numba")
        env.pop("PYTHONDONTWRITEBYTECODE", None)  # an installed package has its .pyc
        return env

    def check_source(self) -> None:
        """Fail unless this side's processes import the package from its own root."""
        found = subprocess.run(
            [sys.executable, "-c", "import gearbox_sim_ros; print(gearbox_sim_ros.__file__)"],
            env=self.env(), cwd=self.cwd, check=True, capture_output=True, text=True,
        ).stdout.strip()  # fmt: skip
        if not Path(found).resolve().is_relative_to(self.root.resolve()):
            raise RuntimeError(f"{self.name}: imports {found}, not its tree {self.root}")

    def empty_cache(self) -> None:
        shutil.rmtree(self.cache, ignore_errors=True)
        self.cache.mkdir(parents=True)

    def run(self, code: str, *args: str) -> tuple[float, float]:
        """Wall and CPU seconds of one process running ``code``."""
        cpu = children_cpu()
        start = time.perf_counter()
        subprocess.run(
            [sys.executable, "-c", code, *args], env=self.env(), cwd=self.cwd, check=True,
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        )  # fmt: skip
        return time.perf_counter() - start, children_cpu() - cpu


def children_cpu() -> float:
    """User + system seconds of the waited-for child processes so far."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


class FirstChunk:
    """Waits in this process for a node's first accelerometer chunk."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node(f"bench_startup_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.count = 0

    def time_node_start(self, side: Side, namespace: str) -> tuple[float, float]:
        """Wall seconds to the first chunk; CPU seconds the node had used by then."""
        from gearbox_sim_msgs.msg import SignalChunk

        from gearbox_sim_ros.ros.qos import stream_qos

        arrived: list[float] = []
        sub = self.node.create_subscription(
            SignalChunk, f"{namespace}/gearbox/accel",
            lambda m: arrived.append(time.perf_counter()), stream_qos(0.1),
        )  # fmt: skip
        start = time.perf_counter()
        proc = subprocess.Popen(
            [sys.executable, "-c", NODE, "--ros-args", "--params-file", str(PARAMS),
             "-r", f"__ns:={namespace}"],
            env=side.env(), cwd=side.cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        try:
            while not arrived:
                if proc.poll() is not None:
                    raise RuntimeError(f"{side.name} node exited: {proc.stderr.read()[-2000:]}")
                if time.perf_counter() - start > 120:
                    raise RuntimeError(f"{side.name} node: no chunk within 120 s")
                self.executor.spin_once(timeout_sec=0.005)
            # the node's CPU up to now, from /proc before it is stopped (stopping costs too)
            fields = Path(f"/proc/{proc.pid}/stat").read_text().rsplit(")", 1)[1].split()
            used = (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        finally:
            proc.terminate()
            proc.wait(timeout=30)
            self.node.destroy_subscription(sub)
        return arrived[0] - start, used


def figures(values: list[float]) -> str:
    return f"{statistics.median(values):7.2f} ({min(values):.2f}-{max(values):.2f})"


#: issue 14 item 3: (figure, key of the measurement, limit, "max" or "min")
TARGETS = (
    ("simulate: cached start to the first chunk", "simulate 0.1 s, cached, process (s)", 0.8),
    ("node: cached start to the first chunk", "node cached start -> 1st chunk (s)", 0.8),
    ("node: first start after install", "node first start -> 1st chunk (s)", 2.0),
)
TARGET_REAL_TIME = 10.0


def print_targets(after: dict[str, list[float]], long: float) -> None:
    """The three figures of issue 14 item 3 for "after", against their targets:
    median (min-max) of the wall times, the CPU seconds beside them."""
    print("\nissue 14 item 3, after (wall: median (min-max); CPU: median):")
    for label, key, limit in TARGETS:
        wall, cpu = after[key], after[key.replace("(s)", "CPU (s)")]
        verdict = "met" if statistics.median(wall) <= limit else "NOT met"
        print(
            f"  {label:44s} {figures(wall)} s wall, {statistics.median(cpu):.2f} s CPU; "
            f"target <= {limit:g} s: {verdict}"
        )
    key = f"simulate {long:g} s, process (s)"
    wall = [long / t for t in after[key]]
    cpu = [long / t for t in after[key.replace("(s)", "CPU (s)")]]
    verdict = "met" if statistics.median(wall) >= TARGET_REAL_TIME else "NOT met"
    print(
        f"  {f'simulate {long:g} s, whole process':44s} {figures(wall)} x real time wall, "
        f"{statistics.median(cpu):.1f} x per CPU second; target >= {TARGET_REAL_TIME:g} x: "
        f"{verdict}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", default=DEFAULT_BEFORE, help="git revision of 'before'")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--long", type=float, default=30.0, help="long simulate duration (s)")
    parser.add_argument(
        "--after-only", action="store_true", help="measure this tree alone (no 'before')"
    )
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", "27")
    work = Path(tempfile.mkdtemp(prefix="bench_startup_"))
    try:
        sides = [Side("after", REPO, work)]
        if not args.after_only:
            sides.insert(0, Side("before", source_tree(args.before, work / "before"), work))
        probe = FirstChunk()
        results: dict[str, dict[str, list[float]]] = {"before": {}, "after": {}}

        def add(side: Side, key: str, measure: Callable[[], tuple[float, float]]) -> None:
            wall, cpu = measure()
            results[side.name].setdefault(key, []).append(wall)
            results[side.name].setdefault(key.replace("(s)", "CPU (s)"), []).append(cpu)

        out = str(work / "out.npz")
        for side in sides:  # bytecode, as an installed package has it
            subprocess.run(
                [sys.executable, "-m", "compileall", "-q", str(side.root / "gearbox_sim_ros")],
                check=True, stdout=subprocess.DEVNULL,
            )  # fmt: skip
        for side in sides:
            side.check_source()
        load0 = os.getloadavg()
        for i in range(args.repeats):
            for side in sides if i % 2 == 0 else sides[::-1]:
                ns = f"/bench_{side.name}_{i}"
                side.empty_cache()
                if side.name == "after":  # as scripts/setup.sh leaves it
                    add(side, "install: compile and cache (s)", lambda s=side: s.run(WARM))
                add(side, "node first start -> 1st chunk (s)",
                    lambda s=side, n=ns: probe.time_node_start(s, n + "a"))  # fmt: skip
                add(side, "node cached start -> 1st chunk (s)",
                    lambda s=side, n=ns: probe.time_node_start(s, n + "b"))  # fmt: skip
                add(
                    side,
                    "simulate 0.1 s, cached, process (s)",
                    lambda s=side: s.run(CLI, "simulate", "--duration", "0.1", "--out", out),
                )
                add(side, f"simulate {args.long:g} s, process (s)",
                    lambda s=side: s.run(CLI, "simulate", "--duration", str(args.long),
                                         "--out", out))  # fmt: skip
            print(f"repeat {i + 1}/{args.repeats} done", file=sys.stderr)
        load1 = os.getloadavg()
        keys = list(results["after"])
        missing = "(not measured)" if args.after_only else "(no such step)"
        print(f"\nstart-up, median (min-max) of {args.repeats} runs; before = {args.before}, "
              f"after = this tree")  # fmt: skip
        print(f"{'':42s} {'before':>20s} {'after':>20s} {'after/before':>12s}")
        for key in keys:
            b = results["before"].get(key)
            a = results["after"][key]
            ratio = f"{statistics.median(a) / statistics.median(b):12.2f}" if b else ""
            print(f"{key:42s} {figures(b) if b else missing:>20s} {figures(a):>20s}{ratio}")
        long_key = f"simulate {args.long:g} s, process (s)"
        for side in sides:
            rtf = [args.long / t for t in results[side.name][long_key]]  # per side measured
            print(
                f"{side.name}: simulate {args.long:g} s real-time factor, whole process: "
                f"{figures(rtf)} x"
            )
        print_targets(results["after"], args.long)
        print(
            f"load average (1/5/15 min) at start {load0[0]:.2f}/{load0[1]:.2f}/{load0[2]:.2f},"
            f" at end {load1[0]:.2f}/{load1[1]:.2f}/{load1[2]:.2f} on {os.cpu_count()} cores"
        )
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
