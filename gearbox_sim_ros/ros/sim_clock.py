"""Following an external ``/clock`` (``use_sim_time``): the simulation keeps its pace.

With ``use_sim_time`` true a ROS node lives in the simulated time of whoever
publishes ``/clock`` (Gazebo, a bag replay). The simulator then does the same:
sample 0 is the ``/clock`` time when the node starts, a chunk is published once
``/clock`` has passed its last sample, and every stamp is in that time. So the
stream runs in step with the clock: at half speed when ``/clock`` runs at half
speed, not at all while it is paused. The node cannot run faster than the
model: when ``/clock`` outpaces it, chunks come late (diagnostics' lateness, in
simulated time) and nothing is skipped. When ``/clock`` jumps back (a looping
bag replay, a restarted simulation), the run restarts at sample 0 from the new
time, as after ``~/reset``.

``rate_factor`` != 1 makes the node its own clock (it publishes ``/clock``), so
both together cannot work; :func:`check_sim_time` rejects that at start.
"""

from __future__ import annotations

import threading

from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from ..model.config import ConfigError
from .convert import time_to_ns


class ClockWaitInterrupted(Exception):
    """SIGINT/SIGTERM while the node waited for its first ``/clock`` message."""


class ClockJumpedBack(Exception):
    """``/clock`` went back in time (to ``now_ns``) while the node waited for it."""

    def __init__(self, now_ns: int) -> None:
        super().__init__(f"/clock jumped back to {now_ns} ns")
        self.now_ns = now_ns


def check_sim_time(use_sim_time: bool, rate_factor: float) -> None:
    """Raise :class:`ConfigError` for the combination that cannot work."""
    if use_sim_time and rate_factor != 1.0:
        raise ConfigError(
            f"use_sim_time = true with rate_factor = {rate_factor:g}: not allowed; with "
            "use_sim_time the node follows the external /clock, with rate_factor != 1 it "
            "is the clock itself (it publishes /clock). Use rate_factor = 1 with "
            "use_sim_time, or use_sim_time = false"
        )


class ExternalClock:
    """The latest ``/clock`` time, and waiting for a given time (thread-safe).

    Parameters
    ----------
    node : the node whose executor delivers ``/clock``.
    stop : set when the node stops; every wait then returns at once.
    """

    def __init__(self, node: Node, stop: threading.Event) -> None:
        self._condition = threading.Condition()
        self._now_ns: int | None = None
        self._jumped_back = False
        self._stop = stop
        # best effort matches any /clock publisher (rclpy's TimeSource subscribes so too)
        qos = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT
        )
        self._subscription = node.create_subscription(Clock, "/clock", self._on_clock, qos)

    def _on_clock(self, msg: Clock) -> None:
        now = time_to_ns(msg.clock)
        with self._condition:
            if self._now_ns is not None and now < self._now_ns:
                self._jumped_back = True
            self._now_ns = now
            self._condition.notify_all()

    def now_ns(self) -> int | None:
        """The last ``/clock`` time received (ns), None before the first."""
        with self._condition:
            return self._now_ns

    def wait_first(self, node: Node, interrupted: threading.Event | None = None) -> int:
        """Spin ``node`` (not yet in its executor) until the first ``/clock``; its time (ns).

        Raises :class:`ClockWaitInterrupted` when ``interrupted`` is set meanwhile.
        """
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        try:
            while self.now_ns() is None:
                if interrupted is not None and interrupted.is_set():
                    raise ClockWaitInterrupted("stopped while waiting for /clock")
                executor.spin_once(timeout_sec=0.1)
        finally:
            executor.remove_node(node)
            executor.shutdown()
        now = self.now_ns()
        assert now is not None
        return now

    def wait_until(self, target_ns: int) -> int | None:
        """Block until ``/clock`` reaches ``target_ns``; how far past it it was then (ns).

        None when the node stops first; raises :class:`ClockJumpedBack` when
        ``/clock`` went back in time since the last call.
        """
        with self._condition:
            while self._now_ns is None or self._now_ns < target_ns:
                if self._jumped_back:
                    self._jumped_back = False
                    raise ClockJumpedBack(self._now_ns)
                if self._stop.is_set():
                    return None
                self._condition.wait(timeout=0.1)
            return self._now_ns - target_ns
