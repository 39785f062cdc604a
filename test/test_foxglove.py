"""The node's optional Foxglove WebSocket server, read by a client speaking the protocol.

The node runs as a process with ``foxglove_port:=0`` (any free port, read from
its log). The client here is a plain WebSocket client (``websockets``) that
does what Foxglove does: negotiate the ``foxglove.sdk.v1`` subprotocol, read
the server's ``advertise``, ``subscribe`` to the channels and decode the binary
message frames (opcode 1: subscription id, log time, payload). The decoded
values are checked against the node's ROS topics received by rclpy.
"""

from __future__ import annotations

import json
import os
import re
import select
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import rclpy
from gearbox_sim_msgs.msg import ChannelStats, SignalChunk
from rclpy.executors import SingleThreadedExecutor
from websockets.sync.client import connect

from gearbox_sim_ros.ros.environment import ros_environment
from gearbox_sim_ros.ros.qos import stream_qos

BIN = Path(sys.executable).parent
NS = "/fox"
TOPICS = {f"{NS}/gearbox/stats", f"{NS}/gearbox/preview", f"{NS}/gearbox/fault_state"}


def _port_from_log(proc: subprocess.Popen, timeout: float) -> int:
    end = time.monotonic() + timeout
    text = ""
    while time.monotonic() < end:
        ready, _, _ = select.select([proc.stderr], [], [], 0.2)
        if ready:
            line = proc.stderr.readline()
            text += line
            match = re.search(r"foxglove websocket server on ws://127\.0\.0\.1:(\d+)", line)
            if match:
                return int(match.group(1))
        if proc.poll() is not None:
            break
    raise AssertionError(f"no Foxglove server in the node's log:\n{text}")


@pytest.mark.timeout(120)
def test_foxglove_clients_get_stats_preview_and_fault_state():
    env = ros_environment()
    node = subprocess.Popen(
        [str(BIN / "gearbox_sim_node"), "--ros-args", "-r", f"__ns:={NS}",
         "-p", "foxglove_port:=0"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    observer = rclpy.create_node(f"test_foxglove_{os.getpid()}", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(observer)
    ros_stats: list[ChannelStats] = []
    ros_accel: list[SignalChunk] = []
    observer.create_subscription(ChannelStats, f"{NS}/gearbox/stats", ros_stats.append,
                                 stream_qos(0.1))  # fmt: skip
    observer.create_subscription(SignalChunk, f"{NS}/gearbox/accel", ros_accel.append,
                                 stream_qos(0.1))  # fmt: skip
    try:
        port = _port_from_log(node, 60.0)
        deadline = time.monotonic() + 20  # the ROS subscriptions match first
        while not (ros_stats and ros_accel) and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        got: dict[str, list[tuple[int, dict]]] = {t: [] for t in TOPICS}
        with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"],
                     open_timeout=10) as ws:  # fmt: skip
            assert ws.subprotocol == "foxglove.sdk.v1"
            channels: dict[int, dict] = {}
            end = time.monotonic() + 20
            while set(c["topic"] for c in channels.values()) != TOPICS:
                assert time.monotonic() < end, f"advertised: {channels}"
                frame = ws.recv(timeout=10)
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg["op"] == "advertise":
                        channels.update({c["id"]: c for c in msg["channels"]})
            for c in channels.values():
                assert c["encoding"] == "json" and c["schemaEncoding"] == "jsonschema"
                assert json.loads(c["schema"])["type"] == "object"
            subs = {i + 1: cid for i, cid in enumerate(channels)}
            ws.send(json.dumps({
                "op": "subscribe",
                "subscriptions": [{"id": s, "channelId": c} for s, c in subs.items()],
            }))  # fmt: skip

            def receive_until(done, seconds: float) -> None:  # noqa: ANN001 - a predicate
                end = time.monotonic() + seconds
                while not done():
                    assert time.monotonic() < end, {t: len(v) for t, v in got.items()}
                    frame = ws.recv(timeout=10)
                    executor.spin_once(timeout_sec=0)
                    if isinstance(frame, bytes) and frame[0] == 0x01:  # message data
                        sub, log_time = struct.unpack_from("<IQ", frame, 1)
                        topic = channels[subs[sub]]["topic"]
                        got[topic].append((log_time, json.loads(frame[13:])))

            faults = got[f"{NS}/gearbox/fault_state"]
            receive_until(
                lambda: len(got[f"{NS}/gearbox/stats"]) >= 5
                and len(got[f"{NS}/gearbox/preview"]) >= 100 and faults, 30.0,
            )  # fmt: skip
            healthy = faults[-1][1]
            # a fault injected over ROS reaches the Foxglove client as the new fault state
            subprocess.run(
                [str(BIN / "gearbox-ros"), "--node", f"{NS}/gearbox_sim", "set",
                 "spall_length_mm=2.0", "spall_width_mm=20.0", "spall_depth_mm=1.0"],
                env=env, check=True, capture_output=True, timeout=60,
            )  # fmt: skip
            receive_until(lambda: faults[-1][1]["id"] > healthy["id"], 30.0)
            spalled = faults[-1][1]
        last = got[f"{NS}/gearbox/stats"][-1][1]["first_sample_index"]
        deadline = time.monotonic() + 10
        while not any(m.first_sample_index >= last for m in ros_stats):
            assert time.monotonic() < deadline, "the ROS stats did not catch up"
            executor.spin_once(timeout_sec=0.05)
    finally:
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
        try:
            node.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            node.kill()
            node.communicate()
        executor.shutdown()
        observer.destroy_node()
        rclpy.shutdown(context=context)
    assert node.returncode == 0

    assert healthy["label"] == "healthy" and healthy["id"] == 0
    assert spalled["label"] == "spall 2.0x20.0x1.0mm@tooth0" and spalled["id"] == 1
    assert spalled["spall_width"] == pytest.approx(0.020)
    for topic, messages in got.items():
        for log_time, msg in messages:
            stamp = msg["header"]["stamp"]
            assert log_time == stamp["sec"] * 1_000_000_000 + stamp["nsec"], topic
    # the same statistics as on the ROS topic, and the statistics of the ROS accel chunk
    ros_by_index = {m.first_sample_index: m for m in ros_stats}
    accel_by_index = {m.first_sample_index: m for m in ros_accel}
    common = [m for _, m in got[f"{NS}/gearbox/stats"] if m["first_sample_index"] in ros_by_index]
    assert common
    for m in common:
        ros = ros_by_index[m["first_sample_index"]]
        assert [c["name"] for c in m["channels"]] == [c.name for c in ros.channels]
        assert [c["rms"] for c in m["channels"]] == [c.rms for c in ros.channels]
        assert [c["kurtosis"] for c in m["channels"]] == [c.kurtosis for c in ros.channels]
        chunk = accel_by_index.get(m["first_sample_index"])
        if chunk is not None:
            x = np.frombuffer(chunk.data, dtype=np.float32).reshape(4, -1).astype(np.float64)
            assert m["channels"][0]["peak"] == pytest.approx(np.abs(x[0]).max(), rel=1e-12)
    preview = [m for _, m in got[f"{NS}/gearbox/preview"]]
    idx = [m["first_sample_index"] for m in preview]
    assert idx == list(range(idx[0], idx[0] + 256 * len(idx), 256))
    assert {c["name"] for c in preview[0]["channels"]} == {
        "sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y",
    }  # fmt: skip
    assert all(c["min"] <= c["mean"] <= c["max"] for m in preview for c in m["channels"])


def test_the_shipped_layout_plots_fields_the_server_serves():
    """config/foxglove_layout.json: every message path names a served topic and schema field."""
    from gearbox_sim_ros.foxglove_server import SCHEMAS

    layout = json.loads((Path(__file__).parents[1] / "config" / "foxglove_layout.json").read_text())
    paths = []
    for config in layout["configById"].values():
        paths += [p["value"] for p in config.get("paths", [])]
        if "topicPath" in config:
            paths.append(config["topicPath"])
    assert len(paths) >= 10
    served = {f"/{topic}": schema for topic, (_, schema) in SCHEMAS.items()}
    for path in paths:
        pattern = r"(/[\w/]+?)(?:\.(\w+)(?:\[:\]\{name==\"(\w+)\"\})?(?:\.(\w+))?)?"
        match = re.fullmatch(pattern, path)
        assert match, path
        topic, field, channel, sub = match.groups()
        assert topic in served, path
        props = served[topic]["properties"]
        if field:
            assert field in props, path
        if sub:
            assert sub in props[field]["items"]["properties"], path
            assert channel in ("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y"), path
    # and it shows every layout panel it defines
    text = json.dumps(layout["layout"])
    assert all(panel in text for panel in layout["configById"])
