"""QoS profiles of the simulator's topics (conventions.md, "QoS").

Signal chunks are reliable with a keep-last history covering a few seconds, so
a reliable subscriber (the default in rclpy and ``ros2 topic echo``) matches
and a short stall of a consumer loses nothing. Fault state and description are
latched (transient local, depth 1) so late subscribers and recorders get them.
"""

from __future__ import annotations

from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)

from ..stream import STREAM_HISTORY, stream_depth


def stream_qos(chunk_duration: float, history_duration: float = STREAM_HISTORY) -> QoSProfile:
    """Reliable, volatile, keep-last covering ``history_duration`` seconds of chunks.

    Parameters
    ----------
    chunk_duration : duration of one chunk (s).
    history_duration : how much data a slow subscriber may lag behind (s).
    """
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=stream_depth(chunk_duration, history_duration),
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


def latched_qos() -> QoSProfile:
    """Reliable, transient local, depth 1: the last message reaches late joiners."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=1,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )


def diagnostics_qos() -> QoSProfile:
    """What ``diagnostic_updater`` uses for ``/diagnostics``: reliable, depth 10."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE
    )


def clock_qos() -> QoSProfile:
    """``/clock``: keep-last 1, reliable (matches rclpy's best-effort TimeSource subscriber too)."""
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE
    )
