"""Pacing schedule, message conversion and client value handling (no node process)."""

from __future__ import annotations

import array

import numpy as np
import pytest
from rcl_interfaces.msg import ParameterType

from gearbox_sim_ros.model.config import GearboxConfig
from gearbox_sim_ros.pacing import PublishStats, Schedule
from gearbox_sim_ros.ros.client import _readable_reason, parse_value, to_parameter_value
from gearbox_sim_ros.ros.convert import time_from_ns, time_to_ns, to_message
from gearbox_sim_ros.session import SimulationSession
from gearbox_sim_ros.stream import sample_stamp_ns


def test_deadlines_are_absolute_and_do_not_drift():
    s = Schedule(51200.0, 5120, 1.0, max_lag=1.0)
    s.restart(1_000)
    # one hour of 0.1 s chunks: the deadline of chunk k is exactly k * 0.1 s after the anchor
    k = 36_000
    assert s.deadline_ns(k * 5120) == 1_000 + k * 100_000_000
    assert s.deadline_ns(5120) == 1_000 + 100_000_000
    half = Schedule(51200.0, 5120, 0.5, max_lag=1.0)
    half.restart(0)
    assert half.deadline_ns(5120) == 200_000_000
    assert Schedule(51200.0, 5120, 0.0, 1.0).deadline_ns(5120) is None


def test_catch_up_within_max_lag_and_restart_beyond():
    s = Schedule(51200.0, 5120, 1.0, max_lag=1.0)
    s.restart(0)
    generation = s.generation
    assert not s.give_up_lag(900_000_000, generation)  # catch up: schedule unchanged
    assert s.deadline_ns(5120) == 100_000_000
    assert s.give_up_lag(2_500_000_000, generation)  # too far behind: start again from now
    assert s.deadline_ns(5120) == 2_600_000_000
    assert s.skipped_chunks == 25 and s.skipped_ns == 2_500_000_000
    s.restart(0)  # a reset in between: a lag measured against the old schedule is stale
    assert not s.give_up_lag(5_000_000_000, generation)


def test_publish_stats():
    stats = PublishStats(0.1, window=10.0)
    for i in range(100):
        stats.add(0.001 * (i % 10), 0.007, 0.1)
    stats.add(0.2, 0.007, 0.1)  # more than half a period late
    p50, p99, worst = stats.lateness_percentiles()
    assert p50 == pytest.approx(0.0045, abs=1e-3)
    assert worst == pytest.approx(0.2)
    assert stats.late_chunks == 1 and stats.chunks == 101
    assert stats.mean_step_time() == pytest.approx(0.007)


def test_stamps_are_exact_in_ns():
    for ns in (0, 1, 999_999_999, 1_000_000_000, 1_797_200_860_708_286_132):
        t = time_from_ns(ns)
        assert 0 <= t.nanosec < 1_000_000_000
        assert time_to_ns(t) == ns


def test_publications_become_messages():
    session = SimulationSession(GearboxConfig(), start_ns=1_700_000_000_123_456_789)
    description, tf, fault, operating = (to_message(p) for p in session.initial_publications())
    assert description.pinion_teeth == 25 and description.sample_rate == 51200.0
    assert fault.label == "healthy" and fault.id == 0
    # every fault parameter by name, SI: the spall's width in m
    faults = {v.name: (v.value, v.unit) for v in fault.faults}
    assert faults["spall.width"] == (0.0, "m") and faults["crack.angle_deg"] == (0.0, "deg")
    assert operating.pinion_speed == pytest.approx(1500 * 2 * np.pi / 60)
    assert operating.effective_sample_index == 0 and operating.load_torque == 20.0
    # the static frames: the gear shaft one centre distance m (z1 + z2) / 2 = 117 mm away
    frames = {t.child_frame_id: t for t in tf.transforms}
    names = ("shaft1", "shaft2", "pinion", "gear", "sensor1", "sensor2")
    assert set(frames) == {f"gearbox/{n}" for n in names}
    assert all(t.header.frame_id == "gearbox" for t in tf.transforms)
    assert time_to_ns(tf.transforms[0].header.stamp) == session.start_ns
    assert frames["gearbox/shaft2"].transform.translation.y == pytest.approx(0.117)
    assert frames["gearbox/sensor2"].transform.translation.z == pytest.approx(0.05)  # span / 2
    assert frames["gearbox/sensor1"].transform.rotation.w == 1.0
    session.step()
    pubs = session.step()
    accel_pub = next(p for p in pubs if p.topic == "gearbox/accel")
    accel = to_message(accel_pub)
    assert accel.first_sample_index == 5120
    assert time_to_ns(accel.header.stamp) == sample_stamp_ns(session.start_ns, 5120, 51200.0)
    assert isinstance(accel.data, array.array) and accel.data.typecode == "f"
    np.testing.assert_array_equal(np.frombuffer(accel.data, np.float32), accel_pub.fields["data"])
    assert list(accel.channel_names) == accel_pub.fields["channel_names"]


def test_client_values():
    assert parse_value("true") is True and parse_value("False") is False
    assert parse_value("20") == 20 and isinstance(parse_value("20"), int)
    assert parse_value("2.5") == 2.5 and parse_value("fast") == "fast"
    # an integer for a double parameter is sent as a double; nothing else is converted
    v = to_parameter_value(20, ParameterType.PARAMETER_DOUBLE)
    assert v.type == ParameterType.PARAMETER_DOUBLE and v.double_value == 20.0
    v = to_parameter_value("fast", ParameterType.PARAMETER_DOUBLE)
    assert v.type == ParameterType.PARAMETER_STRING
    reason = _readable_reason("Wrong parameter type, expected '3' got '4'", ["speed_rpm"])
    assert reason == "speed_rpm: wrong parameter type: expected double, got string"


def test_client_teardown_that_hangs_is_bounded():
    """If rclpy's teardown blocks (it did once after the answer was printed), the
    client dumps the Python stacks and exits 1 at ``TEARDOWN_LIMIT``; it does not
    hang. The hang is made here by a shutdown that sleeps far longer than that."""
    import subprocess
    import sys
    import time

    from gearbox_sim_ros.ros.environment import ros_environment

    code = (
        "import sys, time, rclpy\n"
        "from gearbox_sim_ros.ros import client\n"
        "client.TEARDOWN_LIMIT = 1.0\n"
        "rclpy.try_shutdown = lambda: time.sleep(120)\n"
        "sys.exit(client.main(['echo', '--duration', '0.2']))\n"
    )
    start = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-c", code], env=ros_environment(), capture_output=True, text=True,
        timeout=90,
    )  # fmt: skip
    assert time.monotonic() - start < 60
    assert proc.returncode == 1, proc.stderr
    # the stack names where it hung: the sleeping shutdown, called from the client's main
    assert "Timeout (0:00:01)!" in proc.stderr and "in <lambda>" in proc.stderr
    assert "client.py" in proc.stderr and "in main" in proc.stderr
