"""``gearbox_player``: republish a rosbag2 bag with its original timing (and ``/clock``).

For users without rosbag2 (``ros2 bag play``). Messages are read raw with
rosbags and published as serialized bytes (``publisher.publish(bytes)``), so
nothing is deserialized. Each topic gets a publisher with the QoS the bag
recorded as offered (latched topics stay latched). Message ``i`` is published
at ``t0 + (log_time_i - log_time_0) / rate`` on the wall clock, against an
absolute schedule so delays do not accumulate. With ``--clock`` the player
publishes ``rosgraph_msgs/Clock`` with the bag time (at ``--clock-hz`` and
before each message), for nodes run with ``use_sim_time:=true``; a ``/clock``
topic recorded in the bag is then not replayed.
"""

from __future__ import annotations

import argparse
import signal
import sys
import threading
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from rosbags.highlevel import AnyReader
from rosbags.interfaces import QosDurability, QosReliability
from rosgraph_msgs.msg import Clock

from ..recording.typestore import gearbox_typestore
from .convert import message_class, time_from_ns


def publisher_qos(connection: Any) -> QoSProfile:
    """The first offered QoS recorded for a connection, as an rclpy profile."""
    offered = list(getattr(connection.ext, "offered_qos_profiles", []) or [])
    latched = bool(offered) and offered[0].durability == QosDurability.TRANSIENT_LOCAL
    best_effort = bool(offered) and offered[0].reliability == QosReliability.BEST_EFFORT
    depth = offered[0].depth if offered and offered[0].depth > 0 else 10
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1 if latched else depth,
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
    )


def _time_msg(ns: int) -> Clock:
    return Clock(clock=time_from_ns(ns))


class BagPlayer(Node):
    """Publishes the messages of a bag on its topics at the recorded pace."""

    def __init__(
        self,
        path: str | Path,
        rate: float = 1.0,
        clock: bool = False,
        clock_hz: float = 100.0,
        topics: list[str] | None = None,
    ) -> None:
        super().__init__("gearbox_player")
        if not rate > 0:
            raise ValueError(f"rate = {rate} must be > 0")
        self.path = Path(path)
        self.rate = rate
        self.clock_period = 1.0 / clock_hz if clock and clock_hz > 0 else None
        self.clock_pub = self.create_publisher(Clock, "/clock", 10) if clock else None
        self.topics = set(topics) if topics else None
        self.published = 0

    def play(self, stop: threading.Event, wait_for_subscribers: float = 0.0) -> int:
        """Publish every message once; returns how many were published."""
        with AnyReader([self.path], default_typestore=gearbox_typestore()) as reader:
            connections = [
                c for c in reader.connections
                if (self.topics is None or c.topic in self.topics)
                and not (self.clock_pub is not None and c.topic == "/clock")
            ]  # fmt: skip
            publishers: dict[int, Any] = {}
            by_topic: dict[str, Any] = {}
            for conn in connections:
                if conn.topic not in by_topic:
                    by_topic[conn.topic] = self.create_publisher(
                        message_class(conn.msgtype), conn.topic, publisher_qos(conn)
                    )
                publishers[conn.id] = by_topic[conn.topic]
            if wait_for_subscribers > 0:
                # discovery takes up to a few hundred ms, more on a loaded machine: wait
                # until every played topic has a subscriber, at most wait_for_subscribers s
                waited = [*by_topic.values(), *([self.clock_pub] if self.clock_pub else [])]
                deadline = time.monotonic() + wait_for_subscribers
                while not stop.is_set() and time.monotonic() < deadline:
                    if all(pub.get_subscription_count() > 0 for pub in waited):
                        break
                    stop.wait(0.02)
            t0_wall = time.monotonic()
            t0_bag: int | None = None
            next_clock = 0.0
            for conn, log_ns, raw in reader.messages(connections=connections):
                if t0_bag is None:
                    t0_bag = log_ns
                due = t0_wall + (log_ns - t0_bag) / 1e9 / self.rate
                while True:
                    now = time.monotonic()
                    if self.clock_pub is not None and now >= next_clock:
                        bag_now = t0_bag + int((now - t0_wall) * self.rate * 1e9)
                        self.clock_pub.publish(_time_msg(min(bag_now, log_ns)))
                        next_clock = now + self.clock_period
                    if now >= due or stop.is_set():
                        break
                    wake = due if self.clock_pub is None else min(due, next_clock)
                    stop.wait(max(0.0, wake - now))
                if stop.is_set():
                    break
                if self.clock_pub is not None:
                    self.clock_pub.publish(_time_msg(log_ns))
                publishers[conn.id].publish(bytes(raw))
                self.published += 1
        return self.published


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gearbox_player",
        description="Republish a rosbag2 bag (MCAP or sqlite3) with its original timing.",
    )
    parser.add_argument("bag", help="bag directory")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    parser.add_argument("--clock", action="store_true", help="publish /clock with the bag time")
    parser.add_argument("--clock-hz", type=float, default=100.0, help="/clock rate (Hz)")
    parser.add_argument("--topics", nargs="+", help="only these topics")
    parser.add_argument("--loop", action="store_true", help="play again and again")
    parser.add_argument(
        "--wait",
        type=float,
        default=0.5,
        help="wait at most S s for every played topic to have a subscriber before starting",
    )
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point ``gearbox_player``."""
    # rclpy takes the --ros-args blocks; our parser gets the rest
    argv = sys.argv if argv is None else ["gearbox_player", *argv]
    args = build_parser().parse_args(remove_ros_args(argv)[1:])
    if not (Path(args.bag) / "metadata.yaml").is_file():
        print(f"gearbox_player: error: {args.bag} is not a bag directory", file=sys.stderr)
        return 2
    stop = threading.Event()
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = BagPlayer(args.bag, args.rate, args.clock, args.clock_hz, args.topics)
    try:
        while not stop.is_set():
            node.play(stop, args.wait)
            if not args.loop:
                break
        # latched messages stay available to late subscribers only while we live: brief linger
        stop.wait(0.2)
    finally:
        count = node.published
        node.destroy_node()
        rclpy.try_shutdown()
    print(f"gearbox_player: published {count} messages", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
