"""The simulator node's own bag: the recording state machine, apart from the node.

States: *idle* (``path`` empty, maybe the last ``error``) → :meth:`LiveRecording.start`
→ *recording* → :meth:`LiveRecording.stop` (closed, back to idle) or a write that
fails (the bag is closed as far as it can be, ``error`` says why, back to idle,
``on_failure`` is called so the node can mirror it in its parameters).

The node's simulation thread writes (:meth:`LiveRecording.record`) while its
executor thread starts and stops, so every transition takes the one lock here.
Lock order: the node's session lock before this one, never the reverse.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rclpy.serialization import serialize_message

from .convert import to_message

if TYPE_CHECKING:  # the writer (rosbags, mcap) is imported when a recording starts
    from ..recording.bag_writer import BagRecorder


@dataclass(frozen=True)
class RecordingStatus:
    """What :mod:`.diagnostics` reports about the recording."""

    recording: bool
    path: str
    messages: int
    error: str


class LiveRecording:
    """One bag at a time, labelled from its first message (see the module docstring).

    ``log``: ``(level, text)`` with level ``"info"`` or ``"error"``; ``on_failure``:
    called (on the writing thread) when a write stops the recording.
    """

    def __init__(self, log: Callable[[str, str], None], on_failure: Callable[[], None]) -> None:
        self._log = log
        self._on_failure = on_failure
        self._lock = threading.Lock()
        self._recorder: BagRecorder | None = None
        self._path = ""
        self._first: list[Any] = []
        self._error = ""
        self._messages = 0

    @property
    def active(self) -> bool:
        return self._recorder is not None

    @property
    def path(self) -> str:
        """The bag being written, or the last one ("" before the first)."""
        return self._path

    @property
    def error(self) -> str:
        """Why the last start, write or close failed ("" if none did)."""
        return self._error

    def status(self) -> RecordingStatus:
        with self._lock:
            active = self._recorder is not None
            return RecordingStatus(active, self._path if active else "", self._messages,
                                   self._error)  # fmt: skip

    def start(
        self, path: Path, metadata: dict[str, str], split_duration: float, split_size_bytes: int,
        stream_depth: int, first: Sequence[Any],
    ) -> str:  # fmt: skip
        """Open the bag ``path`` (its parent is created); ``first``: the publications
        (description, fault state) the bag starts with. Returns the path, or the
        one-line reason it could not be opened (then still idle)."""
        from ..recording.bag_writer import BagRecorder, RecordingError

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            recorder = BagRecorder(
                str(path), metadata=metadata, split_duration=split_duration,
                split_size_bytes=split_size_bytes, stream_depth=stream_depth,
            )  # fmt: skip
        except OSError as error:  # RecordingError names the bag path and the cause
            self._error = (
                str(error) if isinstance(error, RecordingError)
                else f"cannot record to {path}: {error}"
            )  # fmt: skip
            self._log("error", self._error)
            return self._error
        with self._lock:
            self._recorder = recorder
            self._path = str(path)
            self._first = list(first)
            self._error = ""
            self._messages = 0
        self._log("info", f"recording to {path}")
        return str(path)

    def stop(self) -> int:
        """Close the bag (if one is open); returns the number of messages written."""
        with self._lock:
            recorder, self._recorder = self._recorder, None
            count = self._messages
            if recorder is not None:
                try:
                    recorder.close()
                except OSError as error:
                    self._error = f"closing {self._path} failed: {error}"
                    self._log("error", self._error)
                else:
                    self._log("info", f"recorded {count} messages to {self._path}")
        return count

    def record(
        self, items: Sequence[tuple[str, str, Any]], log_ns: int, resolve: Callable[[str], str]
    ) -> None:
        """Write published messages ``(topic, type, message)``, if recording; the
        bag's first publications go first (``resolve``: their topic as published)."""
        failed = False
        with self._lock:
            recorder = self._recorder
            if recorder is None:
                return
            try:
                # a latched message published in this same batch (the description at
                # start-up) is not written twice
                published = {topic for topic, _, _ in items}
                for pub in self._first:
                    topic = resolve(pub.topic)
                    if topic in published:
                        continue
                    recorder.write_raw(topic, pub.type_name, log_ns,
                                       serialize_message(to_message(pub)))  # fmt: skip
                    self._messages += 1
                self._first = []
                for topic, type_name, msg in items:
                    recorder.write_raw(topic, type_name, log_ns, serialize_message(msg))
                    self._messages += 1
            except OSError as error:
                self._recorder = None
                self._error = f"recording to {self._path} stopped: {error}"
                self._log("error", self._error)
                try:
                    recorder.close()
                except OSError:
                    pass  # the bag is already broken; the error above says why
                failed = True
        if failed:
            self._on_failure()
