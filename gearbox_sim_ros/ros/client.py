"""``gearbox-ros``: what ``ros2 param`` / ``ros2 topic`` would do for the simulator node.

These machines have no ``ros2`` command line, so this command talks to a
running ``gearbox_sim`` node through its standard interfaces only (parameter
services, its own services, its topics); on a machine with ROS 2 installed
``ros2 param set /gearbox_sim spall_width_mm 20.0`` does the same as
``gearbox-ros set spall_width_mm=20.0``.

Examples::

    gearbox-ros set spall_length_mm=2.0 spall_width_mm=20.0 spall_depth_mm=1.0
    gearbox-ros get spall_width_mm speed_rpm
    gearbox-ros scenario my_scenario.yaml
    gearbox-ros reset
    gearbox-ros summary --duration 5
    gearbox-ros echo gearbox/fault_state --count 1
    gearbox-ros record start /tmp/bags
    gearbox-ros record stop

Exit codes: 0 done, 1 rejected by the node (reasons printed), 2 usage error or
the node did not answer in time.
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import math
import os
import re
import sys
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from gearbox_sim_msgs.msg import FaultState, GearboxDescription, OperatingPoint, SignalChunk
from gearbox_sim_msgs.srv import LoadScenario, StartRecording
from rcl_interfaces.msg import Parameter as ParameterMsg
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import (
    DescribeParameters,
    GetParameters,
    ListParameters,
    SetParametersAtomically,
)
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from std_srvs.srv import Trigger

from ..stream import (
    TOPIC_ACCEL,
    TOPIC_DESCRIPTION,
    TOPIC_FAULT,
    TOPIC_MESH,
    TOPIC_OPERATING,
    TOPIC_TACHO,
    chunk_samples,
)
from .convert import time_to_ns
from .qos import diagnostics_qos, latched_qos, stream_qos
from .shutdown import ignore_stop_signals, interrupt_on_stop_signals

DEFAULT_NODE = "/gearbox_sim"
#: s the node's and rclpy's teardown may take before the command gives up on it
TEARDOWN_LIMIT = 20.0


class ClientError(RuntimeError):
    """The node is not reachable or did not answer in time."""


# ------------------------------------------------------------------ values


def parse_value(text: str) -> bool | int | float | str:
    """``true``/``false``, an integer, a float, else the text itself (like ``ros2 param set``)."""
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def to_parameter_value(value: Any, type_hint: int | None = None) -> ParameterValue:
    """A ``ParameterValue``; an integer becomes a double when the parameter is a double.

    ``ros2 param set`` would send ``20`` as an integer and the node would reject
    it as the wrong type; the parameter's declared type is known here, so the
    obvious meaning is sent instead. Nothing else is converted.
    """
    v = ParameterValue()
    if isinstance(value, bool):
        v.type, v.bool_value = ParameterType.PARAMETER_BOOL, value
    elif isinstance(value, int) and type_hint == ParameterType.PARAMETER_DOUBLE:
        v.type, v.double_value = ParameterType.PARAMETER_DOUBLE, float(value)
    elif isinstance(value, int):
        v.type, v.integer_value = ParameterType.PARAMETER_INTEGER, value
    elif isinstance(value, float):
        v.type, v.double_value = ParameterType.PARAMETER_DOUBLE, value
    else:
        v.type, v.string_value = ParameterType.PARAMETER_STRING, str(value)
    return v


def from_parameter_value(v: ParameterValue) -> Any:
    """The Python value of a scalar or array ``ParameterValue`` (None when not set)."""
    return {
        ParameterType.PARAMETER_BOOL: lambda: v.bool_value,
        ParameterType.PARAMETER_INTEGER: lambda: v.integer_value,
        ParameterType.PARAMETER_DOUBLE: lambda: v.double_value,
        ParameterType.PARAMETER_STRING: lambda: v.string_value,
        ParameterType.PARAMETER_BYTE_ARRAY: lambda: list(v.byte_array_value),
        ParameterType.PARAMETER_BOOL_ARRAY: lambda: list(v.bool_array_value),
        ParameterType.PARAMETER_INTEGER_ARRAY: lambda: list(v.integer_array_value),
        ParameterType.PARAMETER_DOUBLE_ARRAY: lambda: list(v.double_array_value),
        ParameterType.PARAMETER_STRING_ARRAY: lambda: list(v.string_array_value),
    }.get(v.type, lambda: None)()


_TYPE_NAMES = {
    ParameterType.PARAMETER_BOOL: "bool",
    ParameterType.PARAMETER_INTEGER: "integer",
    ParameterType.PARAMETER_DOUBLE: "double",
    ParameterType.PARAMETER_STRING: "string",
}


def _readable_reason(reason: str, names: list[str]) -> str:
    """rclpy's type rejection names neither the parameter nor the types: add both."""
    match = re.match(r"Wrong parameter type, expected '(\d+)' got '(\d+)'", reason)
    if not match:
        return reason
    expected, got = (_TYPE_NAMES.get(int(g), g) for g in match.groups())
    return f"{', '.join(names)}: wrong parameter type: expected {expected}, got {got}"


# ------------------------------------------------------------------ services


class NodeClient:
    """Calls the parameter and simulator services of one ``gearbox_sim`` node.

    Parameters
    ----------
    node : the (caller's) rclpy node used to make the calls; it is spun here.
    target : fully qualified name of the simulator node.
    timeout : how long to wait for a service to appear and to answer (s).
    """

    def __init__(self, node: Node, target: str = DEFAULT_NODE, timeout: float = 10.0) -> None:
        self.node = node
        self.target = target.rstrip("/") if target != "/" else target
        self.timeout = timeout
        self._clients: dict[str, Any] = {}

    def _call(self, srv_type: Any, name: str, request: Any) -> Any:
        service = f"{self.target}/{name}"
        client = self._clients.get(service)
        if client is None:
            client = self._clients[service] = self.node.create_client(srv_type, service)
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise ClientError(f"service {service} is not available (is the node running?)")
        future = client.call_async(request)
        rclpy.spin_until_future_complete(self.node, future, timeout_sec=self.timeout)
        if not future.done():
            client.remove_pending_request(future)
            raise ClientError(f"service {service} did not answer within {self.timeout:g} s")
        return future.result()

    def describe(self, names: Sequence[str]) -> dict[str, Any]:
        """Descriptors by name; unknown names get type ``PARAMETER_NOT_SET``."""
        response = self._call(
            DescribeParameters, "describe_parameters", DescribeParameters.Request(names=list(names))
        )
        return {d.name or n: d for n, d in zip(names, response.descriptors, strict=False)}

    def list(self) -> list[str]:
        response = self._call(ListParameters, "list_parameters", ListParameters.Request())
        return sorted(response.result.names)

    def get(self, names: Sequence[str]) -> dict[str, Any]:
        """Current values by name (None for names the node does not have)."""
        response = self._call(GetParameters, "get_parameters", GetParameters.Request(names=names))
        return {n: from_parameter_value(v) for n, v in zip(names, response.values, strict=True)}

    def set(self, values: dict[str, Any]) -> tuple[bool, list[str]]:
        """Set ``values`` atomically: all apply together or none; returns (ok, reasons)."""
        types = {n: d.type for n, d in self.describe(list(values)).items()}
        unknown = [n for n in values if types.get(n, 0) == ParameterType.PARAMETER_NOT_SET]
        if unknown:
            return False, [f"{n}: no such parameter on {self.target}" for n in unknown]
        request = SetParametersAtomically.Request(
            parameters=[
                ParameterMsg(name=n, value=to_parameter_value(v, types.get(n)))
                for n, v in values.items()
            ]
        )
        result = self._call(SetParametersAtomically, "set_parameters_atomically", request).result
        if result.successful:
            return True, []
        return False, [_readable_reason(result.reason, list(values))]

    def load_scenario(self, text: str = "", path: str = "") -> LoadScenario.Response:
        request = LoadScenario.Request(scenario_yaml=text, scenario_path=path)
        return self._call(LoadScenario, "load_scenario", request)

    def reset(self) -> Trigger.Response:
        return self._call(Trigger, "reset", Trigger.Request())

    def start_recording(
        self, directory: str = "", split_duration: float = 0.0, split_size_bytes: int = 0
    ) -> StartRecording.Response:
        request = StartRecording.Request(
            directory=directory, split_duration=split_duration, split_size_bytes=split_size_bytes
        )
        return self._call(StartRecording, "start_recording", request)

    def stop_recording(self) -> Trigger.Response:
        return self._call(Trigger, "stop_recording", Trigger.Request())


# ------------------------------------------------------------------ topics


@dataclass
class StreamStats:
    """What has arrived on one chunk topic (reset by :meth:`TopicMonitor.snapshot`)."""

    messages: int = 0
    samples: int = 0
    gaps: int = 0
    next_index: int | None = None
    channel_names: list[str] = field(default_factory=list)
    sum_squares: np.ndarray | None = None
    last_stamp_ns: int = 0
    first_receive: float | None = None
    last_receive: float | None = None


class TopicMonitor:
    """Subscribes to the simulator topics and keeps rates, RMS and the latest state.

    Parameters
    ----------
    node : the rclpy node to subscribe with (spin it to receive).
    namespace : namespace of the simulator's topics ('' = the root).
    keep_seconds : how much accelerometer data to keep for spectra (s).
    """

    def __init__(self, node: Node, namespace: str = "", keep_seconds: float = 0.0) -> None:
        self.node = node
        prefix = namespace.rstrip("/") + "/" if namespace else "/"
        self.topics = {t: prefix + t for t in (TOPIC_ACCEL, TOPIC_MESH, TOPIC_TACHO)}
        self.stats = {t: StreamStats() for t in self.topics}
        self.fault: FaultState | None = None
        self.description: GearboxDescription | None = None
        self.diagnostics: DiagnosticArray | None = None
        self.keep_seconds = keep_seconds
        self.accel_chunks: deque[SignalChunk] = deque()
        self.on_fault: Callable[[FaultState], None] | None = None
        qos = stream_qos(0.1)
        for short, full in self.topics.items():
            node.create_subscription(
                SignalChunk, full, lambda m, t=short: self._on_chunk(t, m), qos
            )
        node.create_subscription(FaultState, prefix + TOPIC_FAULT, self._on_fault, latched_qos())
        node.create_subscription(
            GearboxDescription, prefix + TOPIC_DESCRIPTION, self._on_description, latched_qos()
        )
        node.create_subscription(
            DiagnosticArray, "/diagnostics", self._on_diagnostics, diagnostics_qos()
        )
        self._since = time.monotonic()

    def _on_chunk(self, topic: str, msg: SignalChunk) -> None:
        now = time.monotonic()
        s = self.stats[topic]
        n = int(msg.samples_per_channel)
        channels = len(msg.channel_names)
        data = chunk_samples(msg)
        if s.next_index is not None and msg.first_sample_index != s.next_index:
            s.gaps += 1
        s.next_index = int(msg.first_sample_index) + n
        squares = np.einsum("ij,ij->i", data.astype(np.float64), data.astype(np.float64))
        if s.sum_squares is None or len(s.sum_squares) != channels:
            s.sum_squares = squares
        else:
            s.sum_squares = s.sum_squares + squares
        s.channel_names = list(msg.channel_names)
        s.messages += 1
        s.samples += n
        s.last_stamp_ns = time_to_ns(msg.header.stamp)
        s.first_receive = now if s.first_receive is None else s.first_receive
        s.last_receive = now
        if topic == TOPIC_ACCEL and self.keep_seconds > 0:
            self.accel_chunks.append(msg)
            while (
                len(self.accel_chunks) > 1
                and sum(c.samples_per_channel for c in self.accel_chunks) / msg.sample_rate
                > self.keep_seconds
            ):
                self.accel_chunks.popleft()

    def _on_fault(self, msg: FaultState) -> None:
        changed = self.fault is None or self.fault.id != msg.id
        self.fault = msg
        if changed and self.on_fault is not None:
            self.on_fault(msg)

    def _on_description(self, msg: GearboxDescription) -> None:
        self.description = msg

    def _on_diagnostics(self, msg: DiagnosticArray) -> None:
        if any(s.name.startswith("gearbox_sim") for s in msg.status):
            self.diagnostics = msg

    def snapshot(self) -> dict[str, Any]:
        """Rates and RMS since the previous snapshot, the current fault, diagnostics."""
        now = time.monotonic()
        elapsed = max(now - self._since, 1e-9)
        self._since = now
        out: dict[str, Any] = {"elapsed_s": elapsed, "topics": {}}
        for topic, s in self.stats.items():
            entry: dict[str, Any] = {
                "messages": s.messages,
                "rate_hz": s.messages / elapsed,
                "sample_rate_hz": s.samples / elapsed,
                "gaps": s.gaps,
            }
            if s.sum_squares is not None and s.samples:
                entry["rms"] = {
                    name: math.sqrt(v / s.samples)
                    for name, v in zip(s.channel_names, s.sum_squares, strict=True)
                }
            out["topics"][topic] = entry
            self.stats[topic] = StreamStats(next_index=s.next_index)
        if self.fault is not None:
            out["fault"] = {"id": self.fault.id, "label": self.fault.label}
        if self.diagnostics is not None:
            for status in self.diagnostics.status:
                if status.name.endswith("simulation"):
                    out["diagnostics"] = {kv.key: kv.value for kv in status.values}
        return out

    def accel(self) -> tuple[np.ndarray, float, list[str]]:
        """Kept accelerometer data: (channels, samples) array, sample rate (Hz), names."""
        if not self.accel_chunks:
            return np.zeros((0, 0)), math.nan, []
        chunks = list(self.accel_chunks)
        names = list(chunks[-1].channel_names)
        arrays = [chunk_samples(c) for c in chunks]
        return np.concatenate(arrays, axis=1), float(chunks[-1].sample_rate), names


def format_snapshot(snap: dict[str, Any]) -> str:
    """One human-readable block for :meth:`TopicMonitor.snapshot`."""
    lines = []
    fault = snap.get("fault")
    label = f"fault {fault['id']}: {fault['label']}" if fault else "fault: (none received)"
    diag = snap.get("diagnostics", {})
    extra = ""
    if diag:
        extra = (
            f"  rtf {diag.get('real_time_factor', '?')}"
            f"  lateness p99 {diag.get('lateness_p99_ms', '?')} ms"
        )
    lines.append(label + extra)
    for topic, e in snap["topics"].items():
        text = f"  {topic:16s} {e['rate_hz']:6.1f} msg/s {e['sample_rate_hz'] / 1e3:7.2f} kS/s"
        if e["gaps"]:
            text += f"  {e['gaps']} gaps"
        if "rms" in e and topic == TOPIC_ACCEL:
            text += "  rms " + " ".join(f"{k} {v:.4g}" for k, v in e["rms"].items())
        elif "rms" in e:
            text += "  rms " + " ".join(f"{k} {v:.3g}" for k, v in e["rms"].items())
        lines.append(text)
    return "\n".join(lines)


# ------------------------------------------------------------------ command line


def _spin_for(node: Node, seconds: float, until: Callable[[], bool] | None = None) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end and not (until and until()):
        rclpy.spin_once(node, timeout_sec=min(0.05, max(0.0, end - time.monotonic())))


def _cmd_set(client: NodeClient, args: argparse.Namespace) -> int:
    values: dict[str, Any] = {}
    for item in args.assignments:
        name, sep, text = item.partition("=")
        if not sep or not name:
            print(f"gearbox-ros set: expected NAME=VALUE, got {item!r}", file=sys.stderr)
            return 2
        values[name.strip()] = parse_value(text)
    ok, reasons = client.set(values)
    if ok:
        print("set " + ", ".join(f"{k}={v}" for k, v in values.items()) + " (atomically)")
        return 0
    for reason in reasons:
        print(f"rejected: {reason}", file=sys.stderr)
    return 1


def _cmd_get(client: NodeClient, args: argparse.Namespace) -> int:
    names = args.names or client.list()
    values = client.get(names)
    missing = [n for n, v in values.items() if v is None]
    for name, value in values.items():
        if value is not None:
            print(f"{name}: {value}")
    for name in missing:
        print(f"{name}: no such parameter on {client.target}", file=sys.stderr)
    return 1 if missing else 0


def _cmd_scenario(client: NodeClient, args: argparse.Namespace) -> int:
    # send the text, so the node needs no access to this machine's files
    text = sys.stdin.read() if args.file == "-" else Path(args.file).read_text()
    response = client.load_scenario(text=text)
    print(response.message, file=sys.stdout if response.success else sys.stderr)
    return 0 if response.success else 1


def _cmd_reset(client: NodeClient, args: argparse.Namespace) -> int:
    response = client.reset()
    print(response.message)
    return 0 if response.success else 1


def _cmd_record(client: NodeClient, args: argparse.Namespace) -> int:
    if args.action == "start":
        response = client.start_recording(
            args.directory or "", args.split_duration, args.split_size_bytes
        )
        print(response.path if response.success else response.message,
              file=sys.stdout if response.success else sys.stderr)  # fmt: skip
    else:
        response = client.stop_recording()
        print(response.message, file=sys.stdout if response.success else sys.stderr)
    return 0 if response.success else 1


def _cmd_summary(node: Node, args: argparse.Namespace) -> int:
    monitor = TopicMonitor(node, args.namespace)
    # The window opens with the first chunk, not at launch: discovery takes up to a
    # few seconds on a busy machine and would otherwise eat a short --duration.
    def any_chunk() -> bool:
        return any(s.messages for s in monitor.stats.values())

    wait = args.timeout if args.duration > 0 else math.inf  # unbounded: wait for the node
    _spin_for(node, wait, any_chunk)
    if not any_chunk():
        print(f"gearbox-ros summary: no chunk on {', '.join(monitor.topics.values())} "
              f"within --timeout {args.timeout:g} s", file=sys.stderr)  # fmt: skip
        return 1
    end = time.monotonic() + args.duration if args.duration > 0 else math.inf
    received = False
    while time.monotonic() < end:
        _spin_for(node, min(args.interval, end - time.monotonic()))
        snap = monitor.snapshot()
        received = received or any(e["messages"] for e in snap["topics"].values())
        print(json.dumps(snap) if args.json else format_snapshot(snap), flush=True)
    return 0 if received else 1


def _chunk_text(msg: SignalChunk) -> str:
    n = msg.samples_per_channel
    data = chunk_samples(msg)
    rms = np.sqrt(np.mean(np.square(data, dtype=np.float64), axis=1))
    return (
        f"stamp {time_to_ns(msg.header.stamp) / 1e9:.6f} first_sample_index "
        f"{msg.first_sample_index} samples {n} fault_id {msg.fault_id} rms "
        + " ".join(f"{c}={r:.4g}" for c, r in zip(msg.channel_names, rms, strict=True))
    )


def _cmd_echo(node: Node, args: argparse.Namespace) -> int:
    topic = args.topic.lstrip("/")
    types = {
        TOPIC_ACCEL: SignalChunk, TOPIC_MESH: SignalChunk, TOPIC_TACHO: SignalChunk,
        TOPIC_FAULT: FaultState, TOPIC_DESCRIPTION: GearboxDescription,
        TOPIC_OPERATING: OperatingPoint, "diagnostics": DiagnosticArray,
    }  # fmt: skip
    if topic not in types:
        print(f"gearbox-ros echo: unknown topic {args.topic!r}: one of {', '.join(types)}",
              file=sys.stderr)  # fmt: skip
        return 2
    count = 0

    def show(msg: Any) -> None:
        nonlocal count
        count += 1
        if isinstance(msg, SignalChunk):
            print(_chunk_text(msg), flush=True)
        elif isinstance(msg, DiagnosticArray):
            for s in msg.status:
                values = ", ".join(f"{kv.key}={kv.value}" for kv in s.values)
                print(f"{s.name} [{int.from_bytes(s.level, 'little')}] {s.message}: {values}")
        else:
            fields = {k: getattr(msg, k) for k in msg.get_fields_and_field_types()}
            fields["header"] = f"{time_to_ns(msg.header.stamp)} ns {msg.header.frame_id}"
            for k, v in fields.items():
                print(f"{k}: {list(v) if hasattr(v, 'tolist') or isinstance(v, list) else v}")
            print("---", flush=True)

    prefix = args.namespace.rstrip("/") + "/" if args.namespace else "/"
    full = "/diagnostics" if topic == "diagnostics" else prefix + topic
    latched = topic in (TOPIC_FAULT, TOPIC_DESCRIPTION, TOPIC_OPERATING)
    qos = latched_qos() if latched else (diagnostics_qos() if topic == "diagnostics" else
                                        stream_qos(0.1))  # fmt: skip
    node.create_subscription(types[topic], full, show, qos)
    limit = args.count if args.count > 0 else math.inf
    _spin_for(node, args.duration if args.duration > 0 else math.inf, lambda: count >= limit)
    return 0 if count else 1


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gearbox-ros",
        description="Talk to a running gearbox_sim node (what ros2 param/topic would do).",
    )
    parser.add_argument("--node", default=DEFAULT_NODE, help="simulator node (default %(default)s)")
    parser.add_argument(
        "--timeout", type=float, default=10.0,
        help="service timeout; summary --duration N: wait for a chunk (s)",
    )  # fmt: skip
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("set", help="set parameters atomically: NAME=VALUE ...")
    p.add_argument("assignments", nargs="+", metavar="NAME=VALUE")
    p = sub.add_parser("get", help="print parameters (all without names)")
    p.add_argument("names", nargs="*", metavar="NAME")
    p = sub.add_parser("scenario", help="load a fault scenario YAML file ('-' = stdin)")
    p.add_argument("file")
    sub.add_parser("reset", help="back to the healthy start (sample 0)")
    p = sub.add_parser("record", help="start or stop recording a bag in the node")
    p.add_argument("action", choices=("start", "stop"))
    p.add_argument("directory", nargs="?", help="parent directory of the new bag (start)")
    p.add_argument("--split-duration", type=float, default=0.0, help="s per bag file")
    p.add_argument("--split-size-bytes", type=int, default=0, help="bytes per bag file")
    for name, text in (("summary", "live summary: rates, RMS per channel, fault"),):
        p = sub.add_parser(name, help=text)
        p.add_argument("--duration", type=float, default=0.0,
                       help="s from the first chunk (0 = until Ctrl-C)")  # fmt: skip
        p.add_argument("--interval", type=float, default=1.0, help="s between summaries")
        p.add_argument("--json", action="store_true", help="one JSON object per summary")
        p.add_argument("--namespace", default="", help="namespace of the node's topics")
    p = sub.add_parser("echo", help="print messages of one topic, condensed")
    p.add_argument("topic", nargs="?", default=TOPIC_FAULT)
    p.add_argument("--count", type=int, default=0, help="stop after N messages (0 = no limit)")
    p.add_argument("--duration", type=float, default=0.0, help="s (0 = until Ctrl-C)")
    p.add_argument("--namespace", default="", help="namespace of the node's topics")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point ``gearbox-ros``; SIGINT and SIGTERM end it with exit code 0."""
    args = build_parser().parse_args(argv)
    interrupt_on_stop_signals()
    node = None
    try:
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        node = rclpy.create_node(f"gearbox_ros_client_{os.getpid()}")
        if args.command in ("summary", "echo"):
            return {"summary": _cmd_summary, "echo": _cmd_echo}[args.command](node, args)
        client = NodeClient(node, args.node, args.timeout)
        commands = {
            "set": _cmd_set, "get": _cmd_get, "scenario": _cmd_scenario,
            "reset": _cmd_reset, "record": _cmd_record,
        }  # fmt: skip
        return commands[args.command](client, args)
    except ClientError as error:
        print(f"gearbox-ros {args.command}: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"gearbox-ros {args.command}: {error}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, ExternalShutdownException):
        return 0  # SIGINT or SIGTERM: asked to stop, not a failure
    finally:
        ignore_stop_signals()
        # The middleware's teardown hung once in the suite, after the answer was printed
        # (test_colcon_workspace, stop 24; not reproduced in 85 runs). Bounded here: the
        # Python stacks go to stderr and the command exits 1 instead of hanging forever
        # (faulthandler's own thread, which needs no GIL while rclpy's C++ holds it).
        sys.stdout.flush()
        faulthandler.dump_traceback_later(TEARDOWN_LIMIT, exit=True)
        try:
            if node is not None:
                node.destroy_node()
            rclpy.try_shutdown()
        finally:
            faulthandler.cancel_dump_traceback_later()


if __name__ == "__main__":
    sys.exit(main())
