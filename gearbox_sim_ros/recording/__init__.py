"""rosbag2 MCAP recordings written and read with rosbags (no rclpy).

:class:`BagRecorder` writes a bag (live node, live recorder, offline generator
and sweep all use it); :class:`RecordingError` is what every write failure
becomes.

Names are imported on first use (PEP 562 ``__getattr__``): the node imports
:mod:`.typestore` at start, and the writer (rosbags' rosbag2 and mcap) only
when a recording starts (issue 14).
"""

from __future__ import annotations

from ..lazy_names import lazy_names

_LAZY = {
    "BagRecorder": "bag_writer",
    "RecordingError": "bag_writer",
    "serialize_publication": "bag_writer",
}

__all__ = ["BagRecorder", "RecordingError", "serialize_publication"]

__getattr__, __dir__ = lazy_names(__name__, _LAZY, globals())
