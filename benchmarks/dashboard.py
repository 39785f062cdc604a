"""Measure the browser dashboard next to a real-time simulator node.

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/dashboard.py                       # ~1.5 min
    python benchmarks/dashboard.py --phase 20 --screenshots docs

One simulator node runs at real time throughout. The run has three phases of
``--phase`` seconds each, side by side:

A. the node alone;
C. the node and ``gearbox_dashboard`` serving its page data to two plain
   HTTP clients reading the event stream (the dashboard's own load, no browser);
B. the node, the dashboard, and two tabs of Debian's headless Chromium showing
   the page (the dashboard's load plus the browser's rendering, on the same cores);
A'. the node alone again (dashboard stopped, browser closed).

Printed:

* page updates per second in each tab (frames drawn, counted by the page);
* CPU of the dashboard process (utime + stime from ``/proc/<pid>/stat``) in %
  of one core over phase B, and of the node in every phase (Chromium's own
  CPU is printed too, for information: it is the viewer, not the dashboard);
* the simulator's lateness in each phase: delivery delay of each accel chunk
  at a subscriber in this process (receive time minus the time the chunk's
  last sample was due; stamps are wall-clock time) p50/p99, and the node's
  late-chunk count (``/diagnostics``) during the phase;
* after phase B's measurement, the time from clicking "Apply" on a spall
  change in the page to the page showing the new fault state (``--changes``
  changes, alternately spall on and off), measured in the page with
  ``performance.now()``.

With ``--screenshots DIR`` it saves the page healthy and with the spall
(``dashboard_healthy.png``, ``dashboard_spall.png``).
"""

from __future__ import annotations

import argparse
import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from gearbox_sim_msgs.msg import SignalChunk
from rclpy.executors import SingleThreadedExecutor

from gearbox_sim_ros.ros.convert import time_to_ns
from gearbox_sim_ros.ros.qos import diagnostics_qos, stream_qos

# the browser driver is a test helper (Playwright is a development dependency)
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))
from headless_browser import chromium  # noqa: E402

BIN = Path(sys.executable).parent
NS = "/bench_dash"
TICKS = os.sysconf("SC_CLK_TCK")

MEASURE_CHANGE = """async ([label]) => {
  const t0 = performance.now();
  document.getElementById('apply').click();
  while (!document.getElementById('fault').textContent.includes(label)) {
    await new Promise((r) => setTimeout(r, 5));
    if (performance.now() - t0 > 10000) return null;
  }
  return performance.now() - t0;
}"""


def cpu_seconds(pid: int) -> float:
    """utime + stime of a process (s)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICKS


def tree_cpu_seconds(root: int) -> float:
    """CPU of a process and all its descendants (Chromium is many processes)."""
    children: dict[int, list[int]] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        children.setdefault(int(fields[1]), []).append(int(stat.parent.name))
    total, todo = 0.0, [root]
    while todo:
        pid = todo.pop()
        try:
            total += cpu_seconds(pid)
        except OSError:
            continue
        todo.extend(children.get(pid, []))
    return total


class Probe:
    """Accel chunks and the node's diagnostics, received in this process."""

    def __init__(self) -> None:
        rclpy.init()
        self.node = rclpy.create_node(f"bench_dashboard_{os.getpid()}")
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)
        self.delays: list[tuple[float, float]] = []  # (receive monotonic, delay s)
        self.late_chunks = 0
        self.node.create_subscription(SignalChunk, f"{NS}/gearbox/accel", self._on_chunk,
                                      stream_qos(0.1))  # fmt: skip
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag,
                                      diagnostics_qos())  # fmt: skip

    def _on_chunk(self, msg: SignalChunk) -> None:
        due = time_to_ns(msg.header.stamp) + round(msg.samples_per_channel * 1e9 / msg.sample_rate)
        self.delays.append((time.monotonic(), (time.time_ns() - due) / 1e9))

    def _on_diag(self, msg: DiagnosticArray) -> None:
        for s in msg.status:
            if s.hardware_id == f"{NS}/gearbox_sim" and s.name.endswith("simulation"):
                self.late_chunks = int({kv.key: kv.value for kv in s.values}["late_chunks"])

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()


def phase(probe: Probe, seconds: float, pids: dict[str, int]) -> dict[str, float]:
    """Spin for ``seconds``; delays, late chunks and CPU (% of a core) of ``pids`` over it."""
    cpu0 = {k: tree_cpu_seconds(p) if k == "chromium" else cpu_seconds(p) for k, p in pids.items()}
    late0 = probe.late_chunks
    t0 = time.monotonic()
    probe.spin(seconds)
    t1 = time.monotonic()
    delays = np.array([d for t, d in probe.delays if t0 <= t < t1])
    out = {
        "chunks": float(delays.size),
        "delay_p50_ms": float(np.percentile(delays, 50) * 1e3),
        "delay_p99_ms": float(np.percentile(delays, 99) * 1e3),
        "late": float(probe.late_chunks - late0),
    }
    for k, p in pids.items():
        used = (tree_cpu_seconds(p) if k == "chromium" else cpu_seconds(p)) - cpu0[k]
        out[f"cpu_{k}"] = 100.0 * used / (t1 - t0)
    return out


def stop(proc: subprocess.Popen) -> int:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        return proc.wait(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        return proc.wait()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--phase", type=float, default=20.0, help="s per phase (default 20)")
    parser.add_argument("--changes", type=int, default=6, help="fault changes timed on the page")
    parser.add_argument("--screenshots", type=Path, help="save page screenshots into DIR")
    args = parser.parse_args()
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 199)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env = dict(os.environ)
    print(f"ROS_DOMAIN_ID={env['ROS_DOMAIN_ID']}, {args.phase:g} s per phase", flush=True)

    sim = subprocess.Popen(
        [str(BIN / "gearbox_sim_node"), "--ros-args", "-r", f"__ns:={NS}"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    probe = Probe()
    results: dict[str, dict[str, float]] = {}
    try:
        deadline = time.monotonic() + 90
        while len(probe.delays) < 20:
            if time.monotonic() > deadline or sim.poll() is not None:
                print("the node did not start", file=sys.stderr)
                return 1
            probe.spin(0.2)
        results["A: node alone"] = phase(probe, args.phase, {"node": sim.pid})

        dash = subprocess.Popen(
            [str(BIN / "gearbox_dashboard"), "--namespace", NS, "--port", "0"],
            env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True,
        )  # fmt: skip
        url = re.search(r"serving (\S+)", dash.stdout.readline()).group(1)
        readers = [StreamReader(url) for _ in range(2)]
        probe.spin(3.0)  # settle
        results["C: node + dashboard, 2 streams"] = phase(
            probe, args.phase, {"node": sim.pid, "dashboard": dash.pid}
        )
        stream_rates = [r.stop() for r in readers]
        updates: list[float] = []
        latencies: list[float] = []
        with chromium() as browser:
            tabs = []
            for _ in range(2):
                tab = browser.new_page()
                tab.goto(url)
                tab.wait_for_function("window.gearboxDashboard.frames >= 5", timeout=60000)
                tabs.append(tab)
            probe.spin(2.0)  # settle
            frames0 = [t.evaluate("window.gearboxDashboard.frames") for t in tabs]
            t0 = time.monotonic()
            pids = {"node": sim.pid, "dashboard": dash.pid, "chromium": browser_pid()}
            results["B: node + dashboard + 2 tabs"] = phase(probe, args.phase, pids)
            elapsed = time.monotonic() - t0
            frames1 = [t.evaluate("window.gearboxDashboard.frames") for t in tabs]
            updates = [(b - a) / elapsed for a, b in zip(frames0, frames1, strict=True)]

            page = tabs[0]
            page.wait_for_selector("#params .param")
            if args.screenshots:
                args.screenshots.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(args.screenshots / "dashboard_healthy.png"))
            for i in range(args.changes):
                spall = i % 2 == 0
                page.fill("#p-spall_length_mm", "2")
                page.fill("#p-spall_depth_mm", "1")
                page.fill("#p-spall_width_mm", "20" if spall else "0")
                ms = page.evaluate(MEASURE_CHANGE, ["spall 2.0x20.0x1.0mm" if spall else "healthy"])
                latencies.append(float("nan") if ms is None else ms)
                probe.spin(1.0)
                if spall and i == 0 and args.screenshots:
                    probe.spin(1.5)  # the 1 s spectra windows fill with the spalled signal
                    page.screenshot(path=str(args.screenshots / "dashboard_spall.png"))
        dash_code = stop(dash)
        probe.spin(2.0)
        results["A': node alone again"] = phase(probe, args.phase, {"node": sim.pid})
    finally:
        probe.close()
        sim_code = stop(sim)

    print(
        f"\nevent-stream frames per second (phase C): {stream_rates[0]:.2f}, {stream_rates[1]:.2f}"
    )
    print(f"page updates per second: tab 1 {updates[0]:.2f}, tab 2 {updates[1]:.2f} (target >= 5)")
    lat = np.array(latencies)
    print(
        f"click 'Apply' -> new fault state on the page ({len(lat)} changes): median "
        f"{np.nanmedian(lat):.0f} ms, max {np.nanmax(lat):.0f} ms (target < 1000 ms)"
    )
    print(f"\n{'phase':32s} node CPU  dash CPU  chromium   chunk delay p50/p99   late")
    for name, r in results.items():
        dash_cpu = f"{r['cpu_dashboard']:7.1f} %" if "cpu_dashboard" in r else "        -"
        chrome = f"{r['cpu_chromium']:7.1f} %" if "cpu_chromium" in r else "        -"
        print(
            f"{name:32s} {r['cpu_node']:6.1f} %  {dash_cpu} {chrome}   "
            f"{r['delay_p50_ms']:7.2f} / {r['delay_p99_ms']:7.2f} ms  {r['late']:4.0f}"
        )
    a, b = results["A: node alone"], results["B: node + dashboard + 2 tabs"]
    c = results["C: node + dashboard, 2 streams"]
    print(
        f"\nchunk delay p99 vs phase A: {c['delay_p99_ms'] / a['delay_p99_ms']:.2f}x with the "
        f"dashboard (C), {b['delay_p99_ms'] / a['delay_p99_ms']:.2f}x with it and 2 Chromium tabs "
        f"(B); dashboard CPU {c['cpu_dashboard']:.1f} % (C), {b['cpu_dashboard']:.1f} % (B) of "
        "one core (target < 15 %)"
    )
    print(f"exit codes: dashboard {dash_code}, node {sim_code}")
    return 0


class StreamReader:
    """Reads ``/api/stream`` in a thread, as a tab would, counting frames."""

    def __init__(self, url: str) -> None:
        self.frames = 0
        self._stop = threading.Event()
        self._response = urllib.request.urlopen(url + "api/stream?channel=sensor1_x", timeout=30)
        self._t0 = time.monotonic()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            for line in self._response:
                if self._stop.is_set():
                    break
                if line.startswith(b"event: frame"):
                    self.frames += 1
        except (OSError, ValueError):
            pass  # closed by stop()

    def stop(self) -> float:
        """Stop; returns frames per second received."""
        rate = self.frames / (time.monotonic() - self._t0)
        self._stop.set()
        self._response.close()
        return rate


def browser_pid() -> int:
    """The pid of the headless Chromium this process started (its direct child)."""
    me = os.getpid()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:
            continue
        name = text[text.index("(") + 1 : text.rindex(")")]
        fields = text.rsplit(")", 1)[1].split()
        parent = int(fields[1])
        if name.startswith("chrom") and not comm(parent).startswith("chrom"):
            if is_descendant(parent, me):  # the browser process, not one of its children
                return int(stat.parent.name)
    raise RuntimeError("no Chromium process found")


def comm(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return ""


def is_descendant(pid: int, ancestor: int) -> bool:
    while pid > 1:
        if pid == ancestor:
            return True
        try:
            pid = int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
        except OSError:
            return False
    return False


if __name__ == "__main__":
    sys.exit(main())
