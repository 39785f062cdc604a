"""The gearbox_sim node as a real process, observed from this (another) process.

One node process (started from its entry point with the default parameter
file) serves most tests; the signal tests start their own, in their own
namespaces. Everything runs on a private ROS_DOMAIN_ID with localhost-only
discovery. Assertions are about data (indices, sizes, stamps, labels, spectra),
not about timing, apart from coarse rates averaged over seconds.
"""

from __future__ import annotations

import json
import math
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from gearbox_sim_msgs.msg import FaultState, GearboxDescription, OperatingPoint, SignalChunk
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters, SetParametersAtomically
from rclpy.executors import SingleThreadedExecutor
from rosgraph_msgs.msg import Clock

from gearbox_sim_ros.analysis import amplitude_at, envelope_spectrum
from gearbox_sim_ros.analysis.kurtogram import select_band_by_kurtosis
from gearbox_sim_ros.model import GearboxConfig
from gearbox_sim_ros.model.geometry import characteristic_frequencies
from gearbox_sim_ros.model.manufacturing import gear_train_tooth_errors
from gearbox_sim_ros.ros.client import NodeClient
from gearbox_sim_ros.ros.convert import time_to_ns
from gearbox_sim_ros.ros.environment import ros_environment
from gearbox_sim_ros.ros.qos import latched_qos, stream_qos
from gearbox_sim_ros.stream import chunk_samples

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "gearbox_sim_node.yaml"
NODE_EXE = Path(sys.executable).parent / "gearbox_sim_node"
CLIENT_EXE = Path(sys.executable).parent / "gearbox-ros"
FS = 51200.0
N = 5120  # samples per chunk with the default chunk_duration 0.1 s
F_R1 = 25.0  # pinion shaft frequency at 1500 rpm (Hz)

pytestmark = pytest.mark.timeout(120)


def start_node(
    *extra: str, namespace: str = "", file_size_limit: int | None = None
) -> subprocess.Popen:
    """The node from its entry point with the default parameter file (+ extra -p args).

    ``file_size_limit`` (bytes) makes every file write beyond it fail with EFBIG,
    as a full disk would (Python ignores SIGXFSZ).
    """
    args = [str(NODE_EXE), "--ros-args", "--params-file", str(PARAMS)]
    # the tests record below the temporary directory (see test_node_paths.py for the rule)
    args += ["-p", f"allowed_directories:=['{tempfile.gettempdir()}']"]
    if namespace:
        args += ["-r", f"__ns:={namespace}"]
    for item in extra:
        args += ["-p", item]

    def limit_files() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_size_limit, file_size_limit))

    return subprocess.Popen(
        args, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=limit_files if file_size_limit else None,
    )  # fmt: skip


def stop_node(proc: subprocess.Popen, sig: int = signal.SIGINT) -> tuple[int, str, str]:
    if proc.poll() is None:
        proc.send_signal(sig)
    try:
        out, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
    return proc.returncode, out, err


class Observer:
    """An rclpy node in this process with helpers to wait for data."""

    def __init__(self) -> None:
        ros_environment()
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
        self.node = rclpy.create_node(f"test_sim_node_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.chunks: dict[str, list[tuple[float, SignalChunk]]] = {}
        self.faults: list[FaultState] = []
        self.operating: list[OperatingPoint] = []

    def subscribe_chunks(self, topic: str) -> None:
        self.chunks[topic] = []
        self.node.create_subscription(
            SignalChunk, topic, lambda m: self.chunks[topic].append((time.monotonic(), m)),
            stream_qos(0.1),
        )  # fmt: skip

    def subscribe_faults(self, topic: str = "/gearbox/fault_state") -> None:
        self.node.create_subscription(FaultState, topic, self.faults.append, latched_qos())

    def subscribe_operating(self, topic: str = "/gearbox/operating_point") -> None:
        self.node.create_subscription(OperatingPoint, topic, self.operating.append, latched_qos())

    def spin_until(self, done: Callable[[], bool], timeout: float, what: str) -> None:
        end = time.monotonic() + timeout
        while not done():
            if time.monotonic() > end:
                raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def spin_for(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def client(self, target: str = "/gearbox_sim") -> NodeClient:
        # NodeClient spins self.node with the global executor: give it our context's
        return _ContextClient(self, target)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)


class _ContextClient(NodeClient):
    """NodeClient whose calls spin the observer's executor (private context)."""

    def __init__(self, observer: Observer, target: str) -> None:
        super().__init__(observer.node, target, timeout=15.0)
        self._observer = observer

    def _call(self, srv_type, name, request):  # noqa: ANN001, ANN202
        service = f"{self.target}/{name}"
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(srv_type, service)
        self._observer.spin_until(client.service_is_ready, 15.0, f"service {service}")
        future = client.call_async(request)
        self._observer.spin_until(future.done, 15.0, f"answer of {service}")
        return future.result()


@pytest.fixture(scope="module")
def observer():
    obs = Observer()
    yield obs
    obs.close()


@pytest.fixture(scope="module")
def sim(observer, tmp_path_factory):
    """The shared node process, publishing (its first chunk has arrived)."""
    proc = start_node(f"record_directory:={tmp_path_factory.mktemp('bags')}")
    observer.subscribe_chunks("/gearbox/accel")
    observer.subscribe_chunks("/gearbox/mesh")
    observer.subscribe_chunks("/gearbox/tacho")
    observer.subscribe_faults()
    observer.subscribe_operating()
    try:
        observer.spin_until(
            lambda: (bool(observer.chunks["/gearbox/accel"]) and bool(observer.faults))
            or proc.poll() is not None,
            60.0, "the first chunk",
        )  # fmt: skip
        assert proc.poll() is None, stop_node(proc)
        yield proc
    finally:
        code, out, err = stop_node(proc)
        assert code == 0, f"node exit code {code}:\n{err}"


def _accel_after(observer: Observer, index: int, fault_id: int, seconds: float) -> np.ndarray:
    """sensor1_x samples from chunks at or after ``index`` with ``fault_id``."""
    need = round(seconds * FS / N)

    def chunks() -> list[SignalChunk]:
        return [
            m
            for _, m in observer.chunks["/gearbox/accel"]
            if m.first_sample_index >= index and m.fault_id == fault_id
        ]

    observer.spin_until(lambda: len(chunks()) >= need, 30.0, f"{need} chunks of fault {fault_id}")
    picked = chunks()[:need]
    indices = [m.first_sample_index for m in picked]
    assert np.all(np.diff(indices) == N), "the analysed chunks must be contiguous"
    channel = list(picked[0].channel_names).index("sensor1_x")
    return np.concatenate(
        [np.frombuffer(m.data, np.float32).reshape(-1, N)[channel] for m in picked]
    ).astype(np.float64)


def _settled_after_load_step(observer: Observer, client: NodeClient, load: float) -> int:
    """Set the load; the first sample 1.2 s after the step took effect (the sample
    its operating-point message names), when its transient has died out.

    Counted from the last chunk received instead, the window began earlier by
    however many chunks the observer lagged, and once, late in a full suite, held
    the transient (a healthy f_r1 envelope line of 5.3e3 against the usual 154)."""
    seen = len(observer.operating)
    ok, reasons = client.set({"load_torque_nm": load})
    assert ok, reasons
    observer.spin_until(
        lambda: any(o.load_torque == load for o in observer.operating[seen:]), 10.0,
        "the operating point at the new load",
    )  # fmt: skip
    step = next(o for o in observer.operating[seen:] if o.load_torque == load)
    assert step.effective_sample_index % N == 0
    return int(step.effective_sample_index) + 12 * N


def _envelope_at_fr1(x: np.ndarray) -> float:
    f, a = envelope_spectrum(x, FS)
    return float(amplitude_at(f, a, F_R1, 1.0))


# ------------------------------------------------------------------ stream


def test_chunks_contiguous_sized_and_at_rate(sim, observer):
    start = {t: len(v) for t, v in observer.chunks.items()}
    observer.spin_for(3.0)
    for topic, expected_channels in (
        ("/gearbox/accel", ["sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y"]),
        ("/gearbox/mesh", ["mesh_force", "mesh_stiffness", "transmission_error"]),
        ("/gearbox/tacho", ["pinion_angle", "tacho"]),
    ):
        got = observer.chunks[topic][start[topic] :]
        assert len(got) >= 15, f"{topic}: only {len(got)} chunks in 3 s"
        msgs = [m for _, m in got]
        indices = np.array([m.first_sample_index for m in msgs])
        assert np.all(np.diff(indices) == N), f"{topic}: gap in sample indices"
        assert all(m.samples_per_channel == N for m in msgs)
        assert all(m.sample_rate == FS for m in msgs)
        assert all(list(m.channel_names) == expected_channels for m in msgs)
        assert all(len(m.data) == N * len(expected_channels) for m in msgs)
        # stamps: start + index / fs, exact in ns (no jitter)
        stamps = np.array([time_to_ns(m.header.stamp) for m in msgs])
        start_ns = stamps[0] - round(int(indices[0]) * 1e9 / FS)
        expected = [start_ns + round(int(i) * 1e9 / FS) for i in indices]
        assert stamps.tolist() == expected
        # the configured rate, averaged over the window (catch-up keeps the mean)
        times = [t for t, _ in got]
        rate = (len(got) - 1) / (times[-1] - times[0])
        assert 6.0 < rate < 16.0, f"{topic}: {rate:.1f} chunks/s, configured 10"
    accel = observer.chunks["/gearbox/accel"][-1][1]
    assert accel.header.frame_id == "gearbox"
    assert list(accel.channel_frames) == ["gearbox/sensor1"] * 2 + ["gearbox/sensor2"] * 2
    assert list(accel.channel_units) == ["m/s^2"] * 4


def test_description_and_fault_state_reach_a_late_subscriber(sim, observer):
    late = rclpy.create_node("test_sim_node_late", context=observer.context)
    got: dict[str, object] = {}
    late.create_subscription(
        GearboxDescription, "/gearbox/description", lambda m: got.setdefault("d", m), latched_qos()
    )
    late.create_subscription(
        FaultState, "/gearbox/fault_state", lambda m: got.setdefault("f", m), latched_qos()
    )
    observer.executor.add_node(late)
    try:
        observer.spin_until(lambda: len(got) == 2, 15.0, "description and fault state")
    finally:
        observer.executor.remove_node(late)
        late.destroy_node()
    d, f = got["d"], got["f"]
    assert d.pinion_teeth == 25 and d.gear_teeth == 53
    assert d.sample_rate == FS
    assert list(d.accel_channel_names) == ["sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y"]
    frequencies = dict(zip(d.frequency_names, d.frequencies, strict=True))
    assert frequencies["f_r1"] == pytest.approx(F_R1)
    assert isinstance(f.label, str) and f.label
    assert f.pinion_speed == pytest.approx(1500 * 2 * math.pi / 60)
    # the node's default gearbox is the realistic one: errors drawn within ISO 1328 grade 6
    (errors,) = gear_train_tooth_errors(GearboxConfig())
    assert not d.manufacturing_ideal and d.accuracy_grade == 6 and d.manufacturing_seed == 0
    np.testing.assert_array_equal(
        d.pitch_deviations, np.concatenate([errors.pinion_pitch, errors.gear_pitch])
    )
    assert list(d.shaft_frequencies) == pytest.approx([F_R1, F_R1 * 25 / 53])


# ------------------------------------------------------------------ parameters


def _raw_set(observer: Observer, atomically: bool, **values: ParameterValue) -> list:
    params = [ParameterMsg(name=k, value=v) for k, v in values.items()]
    if atomically:
        srv, name = SetParametersAtomically, "set_parameters_atomically"
    else:
        srv, name = SetParameters, "set_parameters"
    response = observer.client()._call(srv, name, srv.Request(parameters=params))
    return [response.result] if atomically else list(response.results)


def test_invalid_sets_are_rejected_with_reasons(sim, observer):
    client = observer.client()
    before = client.get(["spall_width_mm", "sample_rate", "speed_rpm", "spall_position_mm"])
    faults_before = len(observer.faults)
    fault_id = observer.faults[-1].id

    ok, reasons = client.set({"spall_width_mm": 99.0})  # out of range (contact width 50 mm)
    assert not ok and "out of range" in reasons[0] and "99" in reasons[0]
    ok, reasons = client.set({"sample_rate": 1000.0})  # read-only
    assert not ok and "read-only" in reasons[0]
    ok, reasons = client.set({"speed_rpm": "fast"})  # wrong type
    assert not ok and "type" in reasons[0].lower()
    # an integer for a double, sent as is (what `ros2 param set ... 20` sends)
    (result,) = _raw_set(
        observer, True,
        speed_rpm=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=1000),
    )  # fmt: skip
    assert not result.successful and "type" in result.reason.lower()
    # in range on its own, impossible with the geometry (beyond the tip circle)
    ok, reasons = client.set({"spall_position_mm": 15.0})
    assert not ok and "spall_position_mm" in reasons[0] and "tip" in reasons[0]
    # atomic: a valid value with an invalid one changes nothing
    ok, reasons = client.set({"speed_rpm": 1200.0, "spall_width_mm": 99.0})
    assert not ok
    assert client.get(list(before)) == before

    n = len(observer.chunks["/gearbox/accel"])
    observer.spin_until(
        lambda: len(observer.chunks["/gearbox/accel"]) >= n + 5, 10.0, "chunks after rejections"
    )
    assert all(m.fault_id == fault_id for _, m in observer.chunks["/gearbox/accel"][n:])
    assert all(f.id == fault_id for f in observer.faults[faults_before:])


def test_the_spall_tooth_range_follows_the_member_set_before(sim, observer):
    """ROS checks a set against the descriptor before the node sees it: the
    descriptor holds the widest range (the 53-tooth gear's 0..52), the node the
    member's in effect. Tooth 40 is refused on the pinion with the pinion's
    range; after spall_gear := gear, in a set of its own, it is taken."""
    client = observer.client()
    ok, reasons = client.set({"spall_tooth": 40})
    assert not ok and "spall_tooth = 40 is out of range: allowed 0 <= value <= 24" in reasons[0]
    ok, reasons = client.set({"spall_gear": "gear"})
    assert ok, reasons
    ok, reasons = client.set({"spall_tooth": 40})
    assert ok, reasons
    assert client.get(["spall_gear", "spall_tooth"]) == {"spall_gear": "gear", "spall_tooth": 40}
    ok, reasons = client.set({"spall_tooth": 53})  # beyond every member: ROS's own check
    assert not ok and "Min: 0, Max: 52, value: 53" in reasons[0]
    # and back (a tooth beyond the pinion's is refused while the member changes back)
    ok, _ = client.set({"spall_gear": "pinion"})
    assert not ok
    ok, reasons = client.set({"spall_tooth": 0, "spall_gear": "pinion"})
    assert ok, reasons


def _run_cli(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    """The real CLI; if it has not ended within ``timeout``, SIGABRT makes Python's
    faulthandler print every thread's stack to its stderr, and the test fails with it."""
    env = {**ros_environment(), "PYTHONFAULTHANDLER": "1"}
    proc = subprocess.Popen(
        [str(CLIENT_EXE), *args], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        out, err = proc.communicate()
        raise AssertionError(
            f"gearbox-ros {' '.join(args)}: still running after {timeout:g} s; "
            f"stdout {out!r}; stderr (stacks):\n{err}"
        ) from None
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err)


def test_cli_set_rejects_with_reason_and_summary_shows_the_topics(sim):
    bad = _run_cli("set", "spall_depth_mm=50.0", "speed_rpm=1200")
    assert bad.returncode == 1, bad
    assert "rejected" in bad.stderr and "spall_depth_mm" in bad.stderr, bad.stderr
    summary = _run_cli("summary", "--duration", "2.5", "--json")
    assert summary.returncode == 0, summary
    last = json.loads(summary.stdout.strip().splitlines()[-1])
    accel = last["topics"]["gearbox/accel"]
    assert accel["messages"] >= 3
    assert set(accel["rms"]) == {"sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y"}
    assert all(v > 0 for v in accel["rms"].values())
    assert last["fault"]["label"]
    assert float(last["diagnostics"]["real_time_factor"]) > 0.5


def test_cli_summary_without_a_node_names_the_topics_it_waited_for(sim):
    # the window opens with the first chunk; with none, --timeout ends the wait
    out = _run_cli("--timeout", "1.5", "summary", "--duration", "1", "--namespace", "/absent")
    assert out.returncode == 1, out
    assert "/absent/gearbox/accel" in out.stderr and "--timeout 1.5 s" in out.stderr, out.stderr
    assert out.stdout == "", out.stdout


def test_diagnostics_report_rate_lateness_and_fault(sim, observer):
    got: list[DiagnosticArray] = []
    sub = observer.node.create_subscription(DiagnosticArray, "/diagnostics", got.append, 10)
    try:
        observer.spin_until(lambda: bool(got), 10.0, "/diagnostics")
    finally:
        observer.node.destroy_subscription(sub)
    status = next(s for s in got[-1].status if s.name == "gearbox_sim: simulation")
    values = {kv.key: kv.value for kv in status.values}
    for key in ("real_time_factor", "lateness_p50_ms", "lateness_p99_ms", "late_chunks",
                "skipped_chunks", "fault_label", "fault_id"):  # fmt: skip
        assert key in values, key
    assert values["fault_id"] == str(observer.faults[-1].id)
    assert float(values["lateness_p50_ms"]) >= 0.0


# A load at which the teeth of the realistic default gearbox stay in contact. At the
# paper's 20 N m its static mesh deflection (0.78 um) is below its ~3 um pitch errors:
# the teeth lose contact at tooth changes and no spall or crack stands out of that
# (README, detectability atlas; the paper's spall moved the squared f_r1 envelope line
# 198 -> 234 here). At 300 N m the deflection is about four times the pitch errors and
# the spall's lost stiffness shows as in the paper: the line rises 14.6x over 1 s
# windows (offline, seeds 0, the same state with and without the spall).
CONTACT_LOAD_NM = 300.0


def test_fault_set_changes_state_and_signal(sim, observer):
    client = observer.client()
    healthy_id = observer.faults[-1].id
    assert observer.faults[-1].spall_length == 0.0
    # an operating change: no new fault state (only a fault change makes one)
    index = _settled_after_load_step(observer, client, CONTACT_LOAD_NM)
    healthy = _accel_after(observer, index, healthy_id, 1.0)

    # the paper's spall, atomically (the integers are sent as doubles by the client)
    ok, reasons = client.set({"spall_length_mm": 2, "spall_width_mm": 20, "spall_depth_mm": 1})
    assert ok, reasons
    observer.spin_until(lambda: observer.faults[-1].id != healthy_id, 10.0, "the new fault state")
    fault = observer.faults[-1]
    assert fault.spall_length == pytest.approx(2e-3)
    assert fault.spall_width == pytest.approx(20e-3)
    assert fault.spall_depth == pytest.approx(1e-3)
    assert "spall" in fault.label
    # one fault change, all three values together
    assert [f for f in observer.faults if f.id > healthy_id][0].spall_depth == pytest.approx(1e-3)
    assert fault.effective_sample_index % N == 0
    assert client.get(["spall_width_mm"]) == {"spall_width_mm": 20.0}
    spalled = _accel_after(observer, fault.effective_sample_index, fault.id, 1.0)
    a0, a1 = _envelope_at_fr1(healthy), _envelope_at_fr1(spalled)
    assert a1 > 3.0 * a0, f"envelope at f_r1: healthy {a0:.3g}, spalled {a1:.3g}"

    # the signal stays continuous across the change: no gap in sample indices
    msgs = [m for _, m in observer.chunks["/gearbox/accel"]]
    around = [m.first_sample_index for m in msgs if abs(
        int(m.first_sample_index) - int(fault.effective_sample_index)) <= 3 * N]  # fmt: skip
    assert np.all(np.diff(around) == N)

    ok, reasons = client.set({"spall_length_mm": 0.0, "spall_width_mm": 0.0, "spall_depth_mm": 0.0,
                              "load_torque_nm": 20.0})  # fmt: skip
    assert ok, reasons
    observer.spin_until(lambda: observer.faults[-1].label == "healthy", 10.0, "healthy again")
    assert observer.faults[-1].load_torque == pytest.approx(20.0)


def test_bearing_defect_set_live_changes_state_and_envelope(sim, observer):
    """The bearing defect as live parameters: the kind a string, rejected when it is
    none of the choices; an outer-race defect puts a line at BPFO in the envelope.

    At CONTACT_LOAD_NM: at 20 N m the realistic gearbox's teeth lose contact at tooth
    changes, and their impulses are what the kurtogram's band often has the highest
    kurtosis for (measured offline, the defect set at 0.5/1.0/1.5/2.0 s: the BPFO
    line in that band 0.6x/163x/1.3x/0.8x healthy; in the defect's own band 8.5-17
    kHz 330x at 1.5 s). At 300 N m the teeth stay in contact and the line is at
    least 1e6x healthy in all five offsets tried."""
    client = observer.client()
    ok, reasons = client.set({"bearing_defect": "cage"})
    # the registry's wording of a choice, as everywhere else (config.validate too)
    assert not ok and reasons[0].endswith(
        "bearing_defect = 'cage' is not allowed: allowed values are none, outer, inner, ball"
    )
    before = observer.faults[-1].id
    index = _settled_after_load_step(observer, client, CONTACT_LOAD_NM)
    healthy = _accel_after(observer, index, before, 1.0)
    ok, reasons = client.set({"bearing_defect": "outer", "bearing_defect_width_mm": 1.0,
                              "bearing_defect_depth_mm": 0.1})  # fmt: skip
    assert ok, reasons
    observer.spin_until(lambda: observer.faults[-1].id != before, 10.0, "the defect's state")
    fault = observer.faults[-1]
    assert fault.bearing_defect == "outer" and fault.bearing_defect_bearing == 1
    assert fault.bearing_defect_width == pytest.approx(1e-3)
    assert fault.label.startswith("bearing1 outer 1x0.1mm")
    assert client.get(["bearing_defect"]) == {"bearing_defect": "outer"}
    faulty = _accel_after(observer, fault.effective_sample_index, fault.id, 1.0)
    bpfo = characteristic_frequencies(GearboxConfig())["shaft1_bpfo"]

    def line(x: np.ndarray) -> float:
        band = select_band_by_kurtosis(x, FS, max_frequency=0.4 * FS)
        freqs, amp = envelope_spectrum(x, FS, band=band)
        return float(amplitude_at(freqs, amp, bpfo, tol_hz=1.0))

    assert line(faulty) > 100.0 * line(healthy)
    ok, reasons = client.set({"bearing_defect": "none", "load_torque_nm": 20.0})
    assert ok, reasons
    observer.spin_until(lambda: observer.faults[-1].label == "healthy", 10.0, "healthy again")
    assert observer.faults[-1].load_torque == pytest.approx(20.0)


def test_scenario_applies_changes_at_the_right_times(sim, observer):
    client = observer.client()
    scenario = (
        "- at: 0.5\n  set: {spall_length_mm: 2.0, spall_width_mm: 20.0, spall_depth_mm: 1.0}\n"
        "- at: 1.0\n  set: {crack_angle_deg: 60.0}\n  label: crack appears\n"
    )
    response = client.load_scenario(text=scenario)
    assert response.success, response.message
    assert response.changes == 4
    start = int(re.search(r"starts at sample (\d+)", response.message).group(1))
    assert start % N == 0
    first_new = len(observer.faults)
    observer.spin_until(
        lambda: any("crack" in f.label for f in observer.faults[first_new:]), 15.0, "the crack"
    )
    changes = []
    for f in observer.faults[first_new:]:
        if not changes or changes[-1].id != f.id:
            changes.append(f)
    spall, crack = changes[-2], changes[-1]

    def expected(at: float) -> int:
        # the first chunk boundary at or after the event time (as the session computes it)
        i = start
        while i / FS - start / FS < at:
            i += N
        return i

    assert spall.effective_sample_index == expected(0.5)
    assert crack.effective_sample_index == expected(1.0)
    assert spall.spall_width == pytest.approx(0.02) and spall.crack_angle == 0.0
    assert crack.crack_angle == pytest.approx(math.radians(60.0))
    assert "crack appears" in crack.label
    # stamps: the time of the first sample simulated with each state
    chunk = observer.chunks["/gearbox/accel"][-1][1]
    start_ns = time_to_ns(chunk.header.stamp) - round(int(chunk.first_sample_index) * 1e9 / FS)
    for f in (spall, crack):
        assert time_to_ns(f.header.stamp) == start_ns + round(f.effective_sample_index * 1e9 / FS)
    # the chunks say which state produced them
    by_index = {m.first_sample_index: m.fault_id for _, m in observer.chunks["/gearbox/accel"]}
    observer.spin_until(
        lambda: crack.effective_sample_index in {
            m.first_sample_index for _, m in observer.chunks["/gearbox/accel"]},
        10.0, "the first cracked chunk",
    )  # fmt: skip
    by_index = {m.first_sample_index: m.fault_id for _, m in observer.chunks["/gearbox/accel"]}
    assert by_index[crack.effective_sample_index] == crack.id
    assert by_index[crack.effective_sample_index - N] == spall.id
    # the parameters follow the scenario
    observer.spin_until(
        lambda: client.get(["crack_angle_deg"])["crack_angle_deg"] == 60.0, 10.0,
        "crack_angle_deg parameter to follow the scenario",
    )  # fmt: skip


def test_reset_returns_to_the_healthy_start(sim, observer):
    client = observer.client()
    response = client.reset()
    assert response.success, response.message
    observer.spin_until(
        lambda: observer.chunks["/gearbox/accel"][-1][1].first_sample_index < 10 * N,
        10.0, "chunks from sample 0 again",
    )  # fmt: skip
    observer.spin_until(lambda: observer.faults[-1].label == "healthy", 10.0, "healthy")
    assert observer.faults[-1].id == 0
    observer.spin_until(
        lambda: client.get(["crack_angle_deg", "spall_width_mm"])
        == {"crack_angle_deg": 0.0, "spall_width_mm": 0.0},
        10.0, "parameters back to the start",
    )  # fmt: skip


def test_a_change_that_makes_the_model_diverge_is_rejected(sim, observer):
    """Issue 8 item 3: 5000 N m on a shaft cracked through half its section
    deflects it by millimetres. Set as parameters, the node refuses it with the
    guard's reason; arriving through a scenario (no one to answer), the node
    publishes nothing non-finite, reports ERROR on /diagnostics, keeps the last
    accepted configuration and sets the parameters back."""
    client = observer.client()
    diverging = {"crack_angle_deg": 180.0, "load_torque_nm": 5000.0}
    accepted = client.get(list(diverging))
    fault_id = observer.faults[-1].id
    ok, reasons = client.set(diverging)
    assert not ok
    assert "the model diverged" in reasons[0] and "beyond the physical bound" in reasons[0]
    assert client.get(list(diverging)) == accepted

    diagnostics: list[DiagnosticArray] = []
    sub = observer.node.create_subscription(DiagnosticArray, "/diagnostics", diagnostics.append, 10)
    n = len(observer.chunks["/gearbox/accel"])
    try:
        response = client.load_scenario(text="- at: 0.2\n  set: " + json.dumps(diverging) + "\n")
        assert response.success, response.message

        def model_error() -> str:
            for array in diagnostics:
                for status in array.status:
                    values = {kv.key: kv.value for kv in status.values}
                    if status.name == "gearbox_sim: simulation" and values.get("model_error"):
                        assert status.level == DiagnosticStatus.ERROR
                        return values["model_error"]
            return ""

        observer.spin_until(lambda: bool(model_error()), 15.0, "ERROR on /diagnostics")
    finally:
        observer.node.destroy_subscription(sub)
    assert model_error().startswith(
        "change rejected (crack_angle_deg=180.0, load_torque_nm=5000.0)"
    )
    observer.spin_until(
        lambda: len(observer.chunks["/gearbox/accel"]) >= n + 10, 10.0, "chunks after it"
    )
    # nothing non-finite, and nothing beyond what the same gearbox gave before the
    # change (the realistic default's tooth impacts peak near 100 m/s^2 at 20 N m)
    before = max(np.abs(np.frombuffer(m.data, np.float32)).max()
                 for _, m in observer.chunks["/gearbox/accel"][:n])  # fmt: skip
    for _, m in observer.chunks["/gearbox/accel"][n:]:
        data = np.frombuffer(m.data, np.float32)
        assert np.all(np.isfinite(data)) and np.abs(data).max() < 2.0 * before
        assert m.fault_id == fault_id
    indices = [m.first_sample_index for _, m in observer.chunks["/gearbox/accel"][n:]]
    assert np.all(np.diff(indices) == N), "no chunk is skipped"
    assert client.get(list(diverging)) == accepted
    assert observer.faults[-1].id == fault_id


def test_recording_service_writes_a_bag(sim, observer, tmp_path):
    from rosbags.rosbag2 import Reader

    client = observer.client()
    response = client.start_recording(str(tmp_path))
    assert response.success, response.message
    bag = Path(response.path)
    assert bag.parent == tmp_path
    assert client.get(["record"]) == {"record": True}
    observer.spin_for(1.5)
    stopped = client.stop_recording()
    assert stopped.success, stopped.message
    assert client.get(["record"]) == {"record": False}
    with Reader(bag) as reader:
        topics = {c.topic: c for c in reader.connections}
        assert {"/gearbox/accel", "/gearbox/fault_state", "/gearbox/description"} <= set(topics)
        first = [c.topic for c, _, _ in list(reader.messages())[:3]]
        assert set(first) == {"/gearbox/description", "/tf_static", "/gearbox/fault_state"}
        assert topics["/gearbox/accel"].msgcount >= 8


# ------------------------------------------------------------------ signals, unpaced


def test_sigint_and_sigterm_end_cleanly(tmp_path, observer):
    """Two more nodes: unpaced + /clock (SIGINT), recording from start (SIGTERM)."""
    fast = start_node("rate_factor:=0.0", namespace="/t_fast")
    rec = start_node("record:=true", f"record_directory:={tmp_path}", namespace="/t_rec")
    clocks: list[int] = []
    observer.node.create_subscription(
        Clock, "/clock", lambda m: clocks.append(time_to_ns(m.clock)), 10
    )
    observer.subscribe_chunks("/t_fast/gearbox/accel")
    observer.subscribe_chunks("/t_rec/gearbox/accel")
    diags: list[DiagnosticArray] = []
    observer.node.create_subscription(DiagnosticArray, "/diagnostics", diags.append, 10)
    try:
        observer.spin_until(
            lambda: len(observer.chunks["/t_rec/gearbox/accel"]) >= 5
            and len(observer.chunks["/t_fast/gearbox/accel"]) >= 20,
            60.0, "chunks from both nodes",
        )  # fmt: skip
        # unpaced: the node says so itself (its speed is the benchmarks' business, not a
        # timed test's on a shared machine), and its /clock leads its chunks' stamps
        observer.spin_until(
            lambda: any(st.hardware_id == "/t_fast/gearbox_sim" for a in diags for st in a.status),
            15.0, "diagnostics of the unpaced node",
        )  # fmt: skip
        fast_status = [st for a in diags for st in a.status
                       if st.hardware_id == "/t_fast/gearbox_sim"
                       and st.name == "gearbox_sim: simulation"]  # fmt: skip
        assert fast_status and fast_status[-1].message.startswith("running unpaced")
        m1 = observer.chunks["/t_fast/gearbox/accel"][-1][1]
        assert clocks and max(clocks) >= time_to_ns(m1.header.stamp)
    finally:
        code_int, _, err_int = stop_node(fast, signal.SIGINT)
        code_term, _, err_term = stop_node(rec, signal.SIGTERM)
    assert code_int == 0, err_int
    assert code_term == 0, err_term
    assert "Traceback" not in err_int + err_term
    (bag,) = [p for p in tmp_path.iterdir() if p.name.startswith("gearbox_sim_")]
    assert (bag / "metadata.yaml").exists()
    assert not [p for p in bag.iterdir() if p.name.startswith(".part")], "bag not finished"
    from rosbags.rosbag2 import Reader

    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/t_rec/gearbox/accel"] >= 5
    assert counts["/t_rec/gearbox/fault_state"] >= 1


def test_a_failing_recording_stops_but_the_node_goes_on(tmp_path, observer):
    """Writes fail after 1 MB (a full disk): the recording ends, the stream does not."""
    proc = start_node(
        "record:=true", f"record_directory:={tmp_path}", namespace="/t_full",
        file_size_limit=1_000_000,
    )  # fmt: skip
    statuses: list = []

    def on_diag(msg: DiagnosticArray) -> None:
        statuses.extend(
            s for s in msg.status
            if s.hardware_id == "/t_full/gearbox_sim" and s.name.endswith("recording")
        )  # fmt: skip

    observer.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    observer.subscribe_chunks("/t_full/gearbox/accel")
    chunks = observer.chunks["/t_full/gearbox/accel"]
    try:
        observer.spin_until(
            lambda: any(s.level == b"\x02" for s in statuses) or proc.poll() is not None,
            60.0, "a recording error in /diagnostics",
        )  # fmt: skip
        assert proc.poll() is None, "the node must keep running"
        error = next(s for s in statuses if s.level == b"\x02")
        assert "recording" in error.message and "stopped" in error.message, error.message
        n = len(chunks)
        observer.spin_until(lambda: len(chunks) >= n + 10, 15.0, "chunks after the error")
        indices = [m.first_sample_index for _, m in chunks]
        assert np.all(np.diff(indices) == N)
        client = observer.client("/t_full/gearbox_sim")
        observer.spin_until(
            lambda: client.get(["record"]) == {"record": False}, 10.0, "record to become false"
        )
    finally:
        code, _, err = stop_node(proc)
    assert code == 0, err
    assert "too large" in err or "EFBIG" in err or "stopped" in err


def test_node_runs_the_papers_test_rig_from_its_config_file(observer):
    """config_file:=config/test_rig.yaml (and the rig's motor speed): the node publishes
    the two-stage train's description and signal chunks."""
    rig = REPO / "config" / "test_rig.yaml"
    proc = start_node(f"config_file:={rig}", "speed_rpm:=1200.0", "rate_factor:=0.0",
                      namespace="/t_rig")  # fmt: skip
    got: list[GearboxDescription] = []
    observer.node.create_subscription(
        GearboxDescription, "/t_rig/gearbox/description", got.append, latched_qos()
    )
    observer.subscribe_chunks("/t_rig/gearbox/accel")
    try:
        observer.spin_until(
            lambda: (bool(got) and len(observer.chunks["/t_rig/gearbox/accel"]) >= 3)
            or proc.poll() is not None,
            90.0, "the rig's description and chunks",
        )  # fmt: skip
        assert proc.poll() is None, stop_node(proc)
    finally:
        code, _, err = stop_node(proc, signal.SIGINT)
    assert code == 0, err
    d = got[0]
    assert list(d.stage_pinion_teeth) == [23, 25] and list(d.stage_gear_teeth) == [39, 53]
    assert list(d.shaft_frequencies) == pytest.approx([20.0, 11.79, 5.56], abs=0.01)
    assert list(d.stage_mesh_frequencies) == pytest.approx([460.0, 294.87], abs=0.01)
    assert len(d.pitch_deviations) == 23 + 39 + 25 + 53 and len(d.eccentricities) == 4
    chunks = [m for _, m in observer.chunks["/t_rig/gearbox/accel"]]
    assert all(np.all(np.isfinite(chunk_samples(c))) for c in chunks)
