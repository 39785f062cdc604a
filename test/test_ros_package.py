"""The node as a ROS user meets it: namespaces, parameter files, frames, sim time, ints.

Real node processes from the installed entry point, observed from this process
on the private ROS_DOMAIN_ID; ``/clock`` comes from a separate process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from gearbox_sim_msgs.msg import SignalChunk
from rclpy.executors import SingleThreadedExecutor
from tf2_msgs.msg import TFMessage

from gearbox_sim_ros.ros.convert import time_to_ns
from gearbox_sim_ros.ros.environment import ros_environment
from gearbox_sim_ros.ros.qos import latched_qos, stream_qos

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
SHIPPED_PARAMS = Path(sys.prefix) / "share" / "gearbox_sim_ros" / "config" / "gearbox_sim_node.yaml"
FS = 51200.0
CHUNK_NS = 100_000_000

pytestmark = pytest.mark.timeout(150)

# /clock at half speed from monotonic time, which all processes share: the test
# knows the clock's value at any moment. argv: start monotonic (s), start (ns),
# and optionally a loop period (s of clock time: it jumps back to the start, as a
# looping bag replay does)
HALF_SPEED_CLOCK = """
import sys, time
import rclpy
from builtin_interfaces.msg import Time
from rosgraph_msgs.msg import Clock
m0, t0 = float(sys.argv[1]), int(sys.argv[2])
loop = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0
rclpy.init()
node = rclpy.create_node("half_speed_clock")
pub = node.create_publisher(Clock, "/clock", 10)
try:
    while rclpy.ok():
        elapsed = 0.5 * (time.monotonic() - m0)
        ns = t0 + int((elapsed % loop if loop else elapsed) * 1e9)
        pub.publish(Clock(clock=Time(sec=ns // 10**9, nanosec=ns % 10**9)))
        time.sleep(0.005)
except KeyboardInterrupt:
    pass
"""


class Watch:
    """An rclpy node in this process, spun on demand."""

    def __init__(self) -> None:
        ros_environment()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node(f"test_ros_package_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def chunks(self, topic: str) -> list[tuple[float, SignalChunk]]:
        got: list[tuple[float, SignalChunk]] = []
        self.node.create_subscription(
            SignalChunk, topic, lambda m: got.append((time.monotonic(), m)), stream_qos(0.1)
        )
        return got

    def spin_until(self, done, timeout: float, what: str, proc=None) -> None:  # noqa: ANN001
        end = time.monotonic() + timeout
        while not done():
            if proc is not None and proc.poll() is not None:
                raise AssertionError(f"the node exited while waiting for {what}: "
                                     f"{proc.communicate()}")  # fmt: skip
            if time.monotonic() > end:
                raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture(scope="module")
def watch():
    w = Watch()
    yield w
    w.close()


def _node(*ros_args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [str(BIN / "gearbox_sim_node"), "--ros-args", *ros_args],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def _stop(proc: subprocess.Popen) -> tuple[int, str]:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
    return proc.returncode, err


def _cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(BIN / "gearbox-ros"), *args], env=ros_environment(), capture_output=True,
        text=True, timeout=60,
    )  # fmt: skip


def test_in_a_namespace_the_parameter_file_applies_and_frames_are_prefixed(tmp_path, watch):
    """The shipped file's /** key reaches /line1/gearbox_sim; frames line1/gearbox/...."""
    text = SHIPPED_PARAMS.read_text()
    assert "\n    speed_rpm: 1500.0 " in text
    params = tmp_path / "line1.yaml"  # the shipped file with one value changed
    params.write_text(text.replace("\n    speed_rpm: 1500.0 ", "\n    speed_rpm: 1200.0 "))
    proc = _node("--params-file", str(params), "-r", "__ns:=/line1")
    chunks = watch.chunks("/line1/gearbox/accel")
    try:
        watch.spin_until(lambda: bool(chunks), 60.0, "the first chunk", proc)
        got = _cli("--node", "/line1/gearbox_sim", "get", "speed_rpm", "frame_prefix")
        assert got.returncode == 0, got.stderr
        assert "speed_rpm: 1200.0" in got.stdout, got.stdout  # the file's value, not 1500
        chunk = chunks[0][1]
        assert chunk.header.frame_id == "line1/gearbox"
        assert list(chunk.channel_frames) == ["line1/gearbox/sensor1"] * 2 + [
            "line1/gearbox/sensor2"] * 2  # fmt: skip
        # /tf_static is latched: a subscriber joining now still gets the frames
        tf: list[TFMessage] = []
        watch.node.create_subscription(TFMessage, "/tf_static", tf.append, latched_qos())
        watch.spin_until(
            lambda: any(t.header.frame_id == "line1/gearbox" for m in tf for t in m.transforms),
            15.0, "/tf_static of /line1/gearbox_sim",
        )  # fmt: skip
        ours = [t for m in tf for t in m.transforms if t.header.frame_id == "line1/gearbox"]
        children = {t.child_frame_id: t.transform.translation for t in ours}
        assert set(children) >= {"line1/gearbox/sensor1", "line1/gearbox/sensor2",
                                 "line1/gearbox/shaft1", "line1/gearbox/shaft2"}  # fmt: skip
        assert children["line1/gearbox/shaft2"].y == pytest.approx(0.117)  # centre distance

        # an integer for a double: ROS rejects it as the wrong type (README); gearbox-ros
        # knows the declared type and sends 1000 as 1000.0
        done = _cli("--node", "/line1/gearbox_sim", "set", "speed_rpm=1000")
        assert done.returncode == 0, done.stderr
        got = _cli("--node", "/line1/gearbox_sim", "get", "speed_rpm")
        assert "speed_rpm: 1000.0" in got.stdout, got.stdout
    finally:
        code, err = _stop(proc)
    assert code == 0, err


def test_use_sim_time_follows_a_half_speed_clock(watch):
    """Sample 0 at the first /clock; a chunk goes out once /clock has passed it."""
    m0 = time.monotonic()
    t0 = 1_000_000_000_000  # 1000 s: far from the wall clock, so stamps show their source
    clock = subprocess.Popen(
        [sys.executable, "-c", HALF_SPEED_CLOCK, repr(m0), str(t0)],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip

    def clock_at(monotonic: float) -> int:
        return t0 + int(0.5 * (monotonic - m0) * 1e9)

    proc = _node("--params-file", str(SHIPPED_PARAMS), "-r", "__ns:=/simtime",
                 "-p", "use_sim_time:=true", "-p", "frame_prefix:=rig_a")  # fmt: skip
    chunks = watch.chunks("/simtime/gearbox/accel")
    try:
        watch.spin_until(lambda: bool(chunks), 60.0, "the first chunk", proc)
        first = len(chunks)
        watch.spin_until(lambda: len(chunks) >= first + 25, 30.0, "25 more chunks", proc)
    finally:
        code, err = _stop(proc)
        clock.send_signal(signal.SIGINT)
        clock.communicate(timeout=20)
    assert code == 0, err
    stamps = np.array([time_to_ns(m.header.stamp) for _, m in chunks])
    indices = np.array([m.first_sample_index for _, m in chunks])
    # stamps are in the clock's time, contiguous from sample 0 at its first value
    start = stamps[0] - round(int(indices[0]) * 1e9 / FS)
    assert t0 <= start < clock_at(time.monotonic())
    assert np.array_equal(stamps, start + np.round(indices * 1e9 / FS).astype(np.int64))
    # each chunk went out only once /clock had passed its last sample, and soon after
    lag = np.array([clock_at(t) - (time_to_ns(m.header.stamp) + CHUNK_NS) for t, m in chunks])
    assert (lag >= 0).all(), lag.min()
    assert np.median(lag[first:]) < 50_000_000, np.median(lag[first:])  # < 0.05 s of clock
    # so the stream runs at half speed: 25 chunks (2.5 s of signal) took about 5 s
    (t_a, m_a), (t_b, m_b) = chunks[first], chunks[-1]
    ratio = (m_b.first_sample_index - m_a.first_sample_index) / FS / (t_b - t_a)
    assert 0.4 < ratio < 0.6, ratio
    assert list(chunks[0][1].channel_frames)[0] == "rig_a/sensor1"  # frame_prefix overrides


def test_use_sim_time_restarts_at_sample_0_when_the_clock_jumps_back(watch):
    """A looping replay: /clock runs 1.5 s, then jumps back to its start, again and again."""
    m0, t0, loop = time.monotonic(), 2_000_000_000_000, 1.5
    clock = subprocess.Popen(
        [sys.executable, "-c", HALF_SPEED_CLOCK, repr(m0), str(t0), repr(loop)],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    proc = _node("--params-file", str(SHIPPED_PARAMS), "-r", "__ns:=/simloop",
                 "-p", "use_sim_time:=true")  # fmt: skip
    chunks = watch.chunks("/simloop/gearbox/accel")

    def restarts() -> int:
        return sum(1 for _, m in chunks if m.first_sample_index == 0)

    try:
        watch.spin_until(lambda: restarts() >= 3, 90.0, "two restarts at sample 0", proc)
        assert proc.poll() is None
    finally:
        code, err = _stop(proc)
        clock.send_signal(signal.SIGINT)
        clock.communicate(timeout=20)
    assert code == 0, err
    assert "jumped back" in err
    # each run: contiguous from sample 0, stamped from a time within the clock's loop
    runs: list[list[SignalChunk]] = []
    for _, m in chunks:
        if m.first_sample_index == 0 or not runs:
            runs.append([])
        runs[-1].append(m)
    for run in runs[1:]:  # the first one may have started mid-loop
        start = time_to_ns(run[0].header.stamp)
        assert t0 <= start < t0 + int(loop * 1e9)
        assert [m.first_sample_index for m in run] == [i * 5120 for i in range(len(run))]
        # never beyond the loop: a chunk goes out only once /clock has passed it
        assert time_to_ns(run[-1].header.stamp) + CHUNK_NS <= t0 + int(loop * 1e9)


def test_use_sim_time_with_rate_factor_is_rejected_with_its_reason():
    proc = _node("-p", "use_sim_time:=true", "-p", "rate_factor:=2.0")
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 2, err
    assert "Traceback" not in err
    (line,) = [x for x in err.splitlines() if "error" in x]
    assert "use_sim_time" in line and "rate_factor = 2" in line and "/clock" in line, line
