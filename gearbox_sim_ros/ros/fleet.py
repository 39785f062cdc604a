"""``gearbox_fleet``: N simulated gearboxes live in one process.

Each gearbox is a full :class:`~.sim_node.GearboxSimNode` in its own namespace
(``/gearbox_00``, ``/gearbox_01``, ...), so it has its own topics, faults,
live parameters, services, seed and recording; all of them share the
process's compiled kernel (``assemble.kernel_for`` builds one per topology and
process) and one executor for parameters and services. Every node advances in
its own thread; the kernel releases the GIL (``nogil``), so the integrators of
two gearboxes run on two cores at once.

Parameters come from ordinary ROS parameter files (``--ros-args --params-file
FILE``): the key ``/**`` applies to every gearbox, ``/gearbox_03/gearbox_sim``
to one of them (see ``config/fleet_example.yaml``). Seeds: a gearbox whose own
key sets ``seed`` uses it; every other gearbox ``i`` gets the common seed (the
``/**`` one, else 0) plus ``i``, so no two gearboxes draw the same noise by
accident.

On SIGINT/SIGTERM every node stops and closes its bag; then one line per
gearbox (chunks, late, skipped; lateness percentiles over the last 10 min) goes
to stderr and, with ``--summary FILE``, a JSON file (the fleet benchmark reads it).
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import signal
import sys
import threading
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from ..model.config import ConfigError
from ..model.strict_yaml import load_yaml
from .params_file import check_params_files
from .shutdown import stop_requested
from .sim_clock import ClockWaitInterrupted
from .sim_node import NODE_NAME, GearboxSimNode

MAX_COUNT = 64
#: the interpreter's switch interval in a fleet (s; Python's default is 5 ms). A
#: gearbox thread coming back from the compiled kernel (which runs without the GIL)
#: waits for the GIL until the thread holding it has used up its interval; with 16
#: gearboxes those waits queued up into chunks 50-500 ms late (benchmarks/fleet.py,
#: README "Measured figures")
SWITCH_INTERVAL = 0.001
#: the lateness percentiles (exit summary and /diagnostics) cover the last this many s
#: of chunks: 10 min, longer than the 5 min fleet benchmark, yet the per-second
#: percentile over the window stays cheap (6000 values per gearbox)
SUMMARY_WINDOW = 600.0
#: the executor's longest wait (s). It serves the nodes' services and parameter
#: requests the moment they come; the timeout only sets how often it wakes for
#: nothing, and each wake rebuilds its wait set over every node's entities in
#: Python, holding the GIL (~5 ms with 16 gearboxes: at the 0.1 s of a single node,
#: ~4 % of a core during which no gearbox thread could run). It spins in a thread
#: of its own, so a stop signal (handled by the main thread) is not left waiting.
SPIN_TIMEOUT = 1.0


def kernel_slots() -> threading.BoundedSemaphore:
    """One slot per core this process may run on, held by a gearbox while its kernel
    runs: 16 gearboxes could otherwise put 16 compute-bound threads on 2 cores, among
    which the thread holding the GIL (publishing, while every other gearbox waits for
    it) has to wait for its time slices. With the executor's longer timeout, 16
    gearboxes for 5 min went from 49 to 13-32 late chunks (benchmarks/fleet.py,
    README); the share of each change is within the runs' spread."""
    return threading.BoundedSemaphore(max(1, len(os.sched_getaffinity(0))))


def namespaces(count: int, prefix: str) -> list[str]:
    """``/prefix_00`` ... (two digits at least, so they sort in order).

    >>> namespaces(3, "gearbox")
    ['/gearbox_00', '/gearbox_01', '/gearbox_02']
    """
    width = max(2, len(str(count - 1)))
    return [f"/{prefix}_{i:0{width}d}" for i in range(count)]


def _params_files(ros_args: Sequence[str]) -> list[str]:
    return [ros_args[i + 1] for i, a in enumerate(ros_args[:-1]) if a == "--params-file"]


def _node_keys(namespace: str) -> tuple[str, ...]:
    """The parameter-file keys that name exactly this gearbox's node."""
    ns = namespace.strip("/")
    return (f"/{ns}/{NODE_NAME}", f"{ns}/{NODE_NAME}", f"/{ns}/*", f"{ns}/*")


def fleet_seeds(files: Sequence[str], names: Sequence[str]) -> list[int | None]:
    """Seed override per gearbox: None where its own key in a file sets ``seed``.

    The common seed is the last ``/**`` ``seed`` in the files (rcl's order), else 0.
    """
    common = 0
    own: set[str] = set()
    for path in files:
        data = load_yaml(path, "--params-file")
        if not isinstance(data, Mapping):
            continue
        for key, section in data.items():
            params = section.get("ros__parameters", {}) if isinstance(section, Mapping) else {}
            if "seed" not in params:
                continue
            if key == "/**":
                common = int(params["seed"])
            for ns in names:
                if key in _node_keys(ns):
                    own.add(ns)
    return [None if ns in own else common + i for i, ns in enumerate(names)]


def _parse(argv: Sequence[str]) -> tuple[argparse.Namespace, list[str]]:
    args = list(argv)
    split = args.index("--ros-args") if "--ros-args" in args else len(args)
    parser = argparse.ArgumentParser(
        prog="gearbox_fleet",
        description="Run N simulated gearboxes (gearbox_sim nodes) in one process, each in its "
        "own namespace. Parameters: --ros-args --params-file FILE (key /** for all, "
        "/<namespace>/gearbox_sim for one).",
    )
    parser.add_argument("--count", type=int, required=True, help=f"gearboxes, 1..{MAX_COUNT}")
    parser.add_argument(
        "--prefix", default="gearbox", help="namespace prefix: /PREFIX_00, /PREFIX_01, ..."
    )
    parser.add_argument(
        "--summary", metavar="FILE", help="write the per-gearbox publish summary (JSON) on exit"
    )
    own = parser.parse_args(args[:split])
    if not 1 <= own.count <= MAX_COUNT:
        parser.error(f"--count = {own.count} is out of range: allowed 1..{MAX_COUNT}")
    if not own.prefix.isidentifier():
        parser.error(f"--prefix = {own.prefix!r}: must be a name of letters, digits and _")
    return own, args[split:]


def _cpu_seconds() -> float:
    times = os.times()
    return times.user + times.system


def _spin(
    executor: SingleThreadedExecutor, nodes: Sequence[GearboxSimNode], stop: threading.Event
) -> None:
    """The executor's thread: services and parameters until ``stop`` or a node fails."""
    while not stop.is_set():
        executor.spin_once(timeout_sec=SPIN_TIMEOUT)
        if any(node.failed for node in nodes):
            stop.set()


def main(argv: list[str] | None = None) -> int:
    """Entry point ``gearbox_fleet``: run until SIGINT or SIGTERM, then exit 0."""
    stop = threading.Event()

    def on_signal(signum: int, frame: Any) -> None:  # noqa: ARG001 - the signal API
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    if stop_requested():
        return 0
    own, ros_args = _parse(sys.argv[1:] if argv is None else argv)
    names = namespaces(own.count, own.prefix)
    try:
        check_params_files(ros_args)
        seeds = fleet_seeds(_params_files(ros_args), names)
        rclpy.init(
            args=["gearbox_fleet", *ros_args], signal_handler_options=SignalHandlerOptions.NO
        )
    except Exception as error:  # noqa: BLE001 - bad command line: say why, exit 2
        print(f"gearbox_fleet: error: {str(error).strip().splitlines()[0]}", file=sys.stderr)
        return 2
    nodes: list[GearboxSimNode] = []
    executor = SingleThreadedExecutor()
    slots = kernel_slots()
    gc.disable()  # no full collection while the gearboxes start (frozen below)
    started = time.monotonic()
    cpu0 = _cpu_seconds()
    try:
        for namespace, seed in zip(names, seeds, strict=True):
            overrides = [] if seed is None else [Parameter("seed", Parameter.Type.INTEGER, seed)]
            node = GearboxSimNode(
                interrupted=stop, stats_window=SUMMARY_WINDOW, kernel_slots=slots,
                namespace=namespace, parameter_overrides=overrides,
            )  # fmt: skip
            if own.count > 1 and float(node.get_parameter("rate_factor").value) != 1.0:
                # every node would publish its own simulated time on the one /clock topic
                rate = node.get_parameter("rate_factor").value
                node.destroy_node()
                raise ConfigError(
                    f"rate_factor = {rate}: a fleet of more than one gearbox runs at real "
                    "time (allowed: 1.0)"
                )
            nodes.append(node)
            executor.add_node(node)
            node.start()
            if stop.is_set():
                break
    except ClockWaitInterrupted:
        pass
    except Exception as error:  # noqa: BLE001 - invalid start parameters: say why, exit 2
        where = names[min(len(nodes), len(names) - 1)]
        print(f"gearbox_fleet: error: {where}: {error}", file=sys.stderr)
        for node in nodes:
            node.stop()
            node.destroy_node()
        rclpy.try_shutdown()
        return 2
    # Everything made so far (numba's registries, rclpy, the nodes: ~130 000 objects)
    # lives until exit. Left to the cyclic collector, a full collection walks all of it
    # (~30 ms alone, more with N nodes) while every gearbox thread waits for the GIL:
    # the rare 100-175 ms stalls that made chunks late (benchmarks/fleet.py, README).
    # Frozen without a collection first: the first gearboxes already run, and that one
    # collection made their chunks 35-50 ms late; what start-up left as garbage stays.
    gc.freeze()
    gc.enable()
    sys.setswitchinterval(SWITCH_INTERVAL)
    print(f"gearbox_fleet: {len(nodes)} gearboxes running: {', '.join(names[: len(nodes)])}",
          file=sys.stderr, flush=True)  # fmt: skip
    spinner = threading.Thread(
        target=_spin, args=(executor, nodes, stop), name="gearbox_fleet_executor", daemon=True
    )
    spinner.start()
    try:
        while not stop.wait(1.0):  # the main thread runs the signal handlers meanwhile
            pass
    finally:
        stop.set()
        executor.wake()  # out of its wait now, not at its timeout
        spinner.join(timeout=10.0)
        for node in nodes:
            node.stop()
        summary = {
            "count": len(nodes),
            "wall_s": time.monotonic() - started,
            "cpu_s": _cpu_seconds() - cpu0,
            "gearboxes": [node.publish_summary() for node in nodes],
        }
        for item in summary["gearboxes"]:
            print(
                f"gearbox_fleet: {item['node']}: {item['chunks']} chunks, "
                f"{item['late_chunks']} late, {item['skipped_chunks']} skipped, lateness "
                f"p99 {item['lateness_p99_ms']:.2f} ms, max {item['lateness_max_ms']:.2f} ms",
                file=sys.stderr,
            )
        if own.summary:
            Path(own.summary).write_text(json.dumps(summary, indent=1))
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 1 if any(node.failed for node in nodes) else 0


if __name__ == "__main__":
    sys.exit(main())
