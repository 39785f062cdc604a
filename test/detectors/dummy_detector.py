"""Dummy detectors for the scorecard tests: small real rclpy nodes, no fault analysis.

    python dummy_detector.py MODE [--output bool|diagnostics|score] [--delay S] [--ros-args ...]

MODE ``ok``: always OK; ``alarm``: always alarming; ``onset``: alarms once the
signal it has received reaches the fault onset + ``--delay`` s (the onset read
from gearbox/fault_state: the first state with a fault, from its sample).
It publishes once per accelerometer chunk (and, for ``ok``/``alarm``, also on
a 0.25 s timer before any chunk) on ``/detector/alarm`` (Bool, Float64
score = seconds since the onset, 0 before) or ``/diagnostics``.
It subscribes before it creates its publisher (the harness starts the
simulator once the alarm topic has a publisher).
"""

from __future__ import annotations

import argparse
import signal
import sys

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from gearbox_sim_msgs.msg import FaultState, SignalChunk
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Bool, Float64


def main() -> int:
    argv = rclpy.utilities.remove_ros_args(sys.argv)[1:]
    parser = argparse.ArgumentParser()
    parser.add_argument("mode", choices=["ok", "alarm", "onset"])
    parser.add_argument("--output", choices=["bool", "diagnostics", "score"], default="bool")
    parser.add_argument("--delay", type=float, default=1.0)
    args = parser.parse_args(argv)
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    node = rclpy.create_node(f"dummy_{args.mode}_detector")
    onset: list[int] = []

    def on_fault(msg: FaultState) -> None:
        faulty = (msg.spall_length > 0 and msg.spall_width > 0 and msg.spall_depth > 0) or (
            msg.crack_angle > 0
        )
        if faulty and not onset:
            onset.append(int(msg.effective_sample_index))

    def publish(alarm: bool, score: float) -> None:
        if args.output == "bool":
            pub.publish(Bool(data=alarm))
        elif args.output == "score":
            pub.publish(Float64(data=score))
        else:
            level = DiagnosticStatus.ERROR if alarm else DiagnosticStatus.OK
            status = DiagnosticStatus(level=level, name=f"dummy_{args.mode}: gearbox",
                                      message="alarm" if alarm else "ok")  # fmt: skip
            array = DiagnosticArray(status=[status])
            array.header.stamp = node.get_clock().now().to_msg()
            pub.publish(array)

    def on_chunk(msg: SignalChunk) -> None:
        if args.mode != "onset":
            publish(args.mode == "alarm", 1.0 if args.mode == "alarm" else 0.0)
            return
        end = int(msg.first_sample_index) + int(msg.samples_per_channel)
        since = (end - onset[0]) / msg.sample_rate if onset else 0.0
        publish(bool(onset) and since >= args.delay - 1e-9, max(since, 0.0))

    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # fmt: skip
    node.create_subscription(FaultState, "/gearbox/fault_state", on_fault, latched)
    node.create_subscription(SignalChunk, "/gearbox/accel", on_chunk, 50)
    if args.output == "diagnostics":
        pub = node.create_publisher(DiagnosticArray, "/diagnostics", 10)
    else:
        kind = Bool if args.output == "bool" else Float64
        pub = node.create_publisher(kind, "/detector/alarm", 10)
    if args.mode != "onset":
        node.create_timer(0.25, lambda: publish(args.mode == "alarm", float(args.mode == "alarm")))
    try:
        while not stop and rclpy.ok():
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
