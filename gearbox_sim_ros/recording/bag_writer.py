"""rosbag2 bags (directory with ``metadata.yaml`` and MCAP files) written with rosbags.

:class:`BagRecorder` is what the live node, the live recorder, the offline
generator and the sweep all write through. A bag is a directory ``NAME/``
holding ``metadata.yaml`` and one or more ``NAME_<k>.mcap`` files (profile
``ros2``, ``ros2msg`` schemas, ``cdr`` messages, per-topic offered QoS and
RIHS01 type hashes), as rosbag2 writes them.

Data safety, and why the writer is built the way it is:

* Each file is written by rosbags' :class:`~rosbags.rosbag2.Writer` in a staging
  directory ``NAME/.part_<k>/`` (rosbags' writer creates its own directory) and
  moved to ``NAME/NAME_<k>.mcap`` once complete.
* rosbags keeps up to 1 MiB of messages in memory before writing an MCAP chunk;
  this writer closes the chunk and hands it to the OS as soon as it holds
  ``chunk_bytes`` (default 64 KiB, less than one accelerometer chunk) or spans
  ``flush_interval`` seconds, so a process killed outright loses at most the
  last chunk. ``metadata.yaml`` is written when the bag opens and whenever a
  topic or file is added, so :func:`gearbox_sim_ros.recording.recover.recover_bag`
  can rebuild a readable bag from what is on disk.
* Messages on latched topics (transient-local QoS: fault state, description)
  are remembered and re-written at the start of every split file, so each file
  is labelled on its own.
* Every ``OSError`` (unwritable path, full disk, file-size limit) becomes a
  :class:`RecordingError` that names the path and the cause.
"""

from __future__ import annotations

import errno
import re
import shutil
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Literal

import yaml
from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability
from rosbags.interfaces import QosTime as _QosTime
from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.rosbag2.enums import CompressionFormat, CompressionMode
from rosbags.rosbag2.metadata import dump_qos_v9
from rosbags.typesys.store import Typestore

from ..stream import Publication, stream_depth

# the default split of recordings, defined apart so the node reads it without the writer
from .defaults import DEFAULT_SPLIT_DURATION, DEFAULT_SPLIT_SIZE_BYTES
from .typestore import gearbox_typestore

BAG_VERSION: Literal[8, 9] = 9
CHUNK_BYTES = 64 * 1024  # close an MCAP chunk once it holds this many bytes
FLUSH_INTERVAL = 1.0  # s of log time after which a pending chunk is closed anyway
# default offered QoS depth of the signal topics: what the node offers (5 s of 0.1 s chunks)
STREAM_DEPTH = stream_depth(0.1)
PART_PREFIX = ".part_"

# a ROS namespace: absolute, tokens of letters, digits and underscores not starting
# with a digit (rcl's rules), so a namespace never becomes a path like ../../etc
NAMESPACE_PATTERN = re.compile(r"^/(?:[A-Za-z_][A-Za-z0-9_]*(?:/[A-Za-z_][A-Za-z0-9_]*)*)?$")

#: topics of the simulator that are published latched (transient local, depth 1)
LATCHED_SUFFIXES = (
    "gearbox/fault_state", "gearbox/description", "gearbox/operating_point", "/tf_static",
)  # fmt: skip


class RecordingError(OSError):
    """A bag cannot be created or written; the message names the path and the cause."""

    def __str__(self) -> str:
        # OSError would prefix "[Errno 28]": the message already says it in words
        return str(self.strerror) if self.strerror else super().__str__()


def _qos(durability: QosDurability, reliability: QosReliability, depth: int) -> Qos:
    zero = _QosTime(0, 0)
    # 0x7FFFFFFF s / ns is how rosbag2 writes "infinite" durations; 0 means default
    return Qos(
        QosHistory.KEEP_LAST, depth, reliability, durability, zero, zero,
        QosLiveliness.AUTOMATIC, zero, False,
    )  # fmt: skip


QOS_LATCHED = _qos(QosDurability.TRANSIENT_LOCAL, QosReliability.RELIABLE, 1)
QOS_RELIABLE = _qos(QosDurability.VOLATILE, QosReliability.RELIABLE, STREAM_DEPTH)
QOS_BEST_EFFORT = _qos(QosDurability.VOLATILE, QosReliability.BEST_EFFORT, STREAM_DEPTH)
QOS_PROFILES = {
    "latched": QOS_LATCHED,
    "transient_local": QOS_LATCHED,
    "reliable": QOS_RELIABLE,
    "best_effort": QOS_BEST_EFFORT,
}


def resolve_qos(
    topic: str, qos_profile: str | Qos | list[Qos] | None, depth: int = STREAM_DEPTH
) -> list[Qos]:
    """Offered QoS for a topic: a profile name, Qos object(s), or the default.

    The default is latched for the simulator's fault state and description,
    reliable volatile otherwise; ``depth`` is the history of the volatile ones.
    """
    if qos_profile is None:
        latched = topic.rstrip("/").endswith(LATCHED_SUFFIXES)
        qos_profile = "latched" if latched else "reliable"
    if isinstance(qos_profile, Qos):
        return [qos_profile]
    if isinstance(qos_profile, list):
        return list(qos_profile)
    try:
        profile = QOS_PROFILES[qos_profile]
        if profile.durability == QosDurability.VOLATILE:
            profile = _qos(QosDurability.VOLATILE, profile.reliability, depth)
        return [profile]
    except KeyError:
        raise ValueError(
            f"unknown QoS profile {qos_profile!r}: allowed {', '.join(QOS_PROFILES)}"
        ) from None


def absolute_topic(topic: str, namespace: str = "/") -> str:
    """``gearbox/accel`` in namespace ``/rig1`` is ``/rig1/gearbox/accel``."""
    if topic.startswith("/"):
        return topic
    return f"{namespace.rstrip('/')}/{topic}"


def recording_error(path: Path, action: str, error: BaseException) -> RecordingError:
    """The RecordingError that says what failed on ``path`` and why, in one line."""
    if isinstance(error, RecordingError):
        return error
    if isinstance(error, OSError):
        cause = error.strerror or str(error)
        if error.errno == errno.ENOSPC:
            cause = "no space left on device (disk full)"
        elif error.errno == errno.EFBIG:
            cause = "file too large (file-size limit reached)"
        if action == "write" and error.errno in (errno.ENOSPC, errno.EFBIG, errno.EDQUOT):
            # what was written up to the last flushed chunk is still there
            cause += f"; make it readable with: gearbox-sim recover {path} --out DIR"
        code = error.errno
    else:
        cause, code = str(error), None
    result = RecordingError(code, f"cannot {action} bag {str(path)!r}: {cause}")
    result.filename = str(path)
    return result


@dataclass
class _Topic:
    name: str
    type_name: str
    qos: list[Qos]
    msgdef: str | None
    rihs01: str | None

    @property
    def latched(self) -> bool:
        return any(q.durability == QosDurability.TRANSIENT_LOCAL for q in self.qos)


@dataclass
class _FileStats:
    path: str  # relative to the bag directory
    start: int = 2**63 - 1
    end: int = 0
    count: int = 0
    bytes: int = 0

    def add(self, stamp: int, size: int) -> None:
        self.start = min(self.start, stamp)
        self.end = max(self.end, stamp)
        self.count += 1
        self.bytes += size


class BagRecorder:
    """Write a rosbag2 MCAP bag, optionally split by duration or size.

    Parameters
    ----------
    path : the bag directory to create; it must not exist yet (an empty
        directory is accepted).
    metadata : facts about the run (config YAML, seed, versions), stored as
        ``custom_data`` in ``metadata.yaml`` and in each file's metadata record.
    split_duration : start a new file after this much log time (s); 0 = never.
    split_size_bytes : start a new file once the current one holds this many
        bytes of messages; 0 = never.
    compression : ``"zstd"`` for zstd-compressed MCAP chunks, None for none.
    chunk_bytes : close the pending MCAP chunk once it holds this many bytes.
    flush_interval : close the pending MCAP chunk once it spans this much log
        time (s), so slow topics reach the disk too.
    namespace : prefix for relative topic names (``gearbox/accel`` ->
        ``/gearbox/accel``).
    stream_depth : the offered QoS depth recorded for volatile topics (the
        publisher's keep-last history: the node's, by default for 0.1 s chunks).
    typestore : rosbags typestore (default: standard messages + gearbox_sim_msgs).

    Raises :class:`RecordingError` if the directory cannot be created.
    """

    def __init__(
        self,
        path: str | Path,
        metadata: Mapping[str, str] | None = None,
        split_duration: float = 0.0,
        split_size_bytes: int = 0,
        *,
        compression: str | None = None,
        chunk_bytes: int = CHUNK_BYTES,
        flush_interval: float = FLUSH_INTERVAL,
        namespace: str = "/",
        typestore: Typestore | None = None,
        stream_depth: int = STREAM_DEPTH,
    ) -> None:
        self.stream_depth = int(stream_depth)
        if split_duration < 0 or split_size_bytes < 0:
            raise ValueError("split_duration (s) and split_size_bytes must be >= 0")
        if compression not in (None, "", "none", "zstd"):
            raise ValueError(f"compression = {compression!r}: allowed None or 'zstd'")
        if not NAMESPACE_PATTERN.match(namespace):
            raise ValueError(f"namespace = {namespace!r} is not a ROS namespace (/ or /a/b)")
        self.path = Path(path)
        self.name = self.path.name
        self.metadata = {str(k): str(v) for k, v in (metadata or {}).items()}
        self.split_duration_ns = int(split_duration * 1e9)
        self.split_size_bytes = int(split_size_bytes)
        self.compression = "zstd" if compression == "zstd" else None
        self.chunk_bytes = int(chunk_bytes)
        self.flush_interval_ns = int(flush_interval * 1e9)
        self.namespace = namespace
        self.typestore = typestore or gearbox_typestore()
        self._topics: dict[str, _Topic] = {}
        self._latest_latched: dict[str, tuple[int, bytes]] = {}
        self._topic_counts: dict[str, int] = {}
        self._files: list[_FileStats] = []
        self._writer: Writer | None = None
        self._connections: dict[str, Any] = {}
        self._chunk_start: int | None = None
        self._failed: RecordingError | None = None
        self._closed = False
        self.message_count = 0
        try:
            if self.path.exists() and (not self.path.is_dir() or any(self.path.iterdir())):
                raise RecordingError(
                    errno.EEXIST, f"cannot create bag {str(self.path)!r}: it exists already"
                )
            self.path.mkdir(parents=True, exist_ok=True)
            self._open_file()
        except OSError as error:
            raise recording_error(self.path, "create", error) from None

    # ------------------------------------------------------------ files

    def _part_dir(self, index: int) -> Path:
        return self.path / f"{PART_PREFIX}{index}"

    def _file_name(self, index: int) -> str:
        return f"{self.name}_{index}.mcap"

    def _open_file(self) -> None:
        """Start file number len(self._files) with every known topic declared."""
        index = len(self._files)
        writer = Writer(
            self._part_dir(index), version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP
        )
        if self.compression:
            writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in self.metadata.items():
            writer.set_custom_data(key, value)
        try:
            writer.open()
        except WriterError as error:
            raise OSError(errno.EEXIST, str(error)) from None
        self._writer = writer
        self._connections = {}
        self._chunk_start = None
        self._files.append(_FileStats(self._file_name(index)))
        for topic in self._topics.values():
            self._connect(topic)
        self._write_metadata(final=False)

    def _connect(self, topic: _Topic) -> None:
        assert self._writer is not None
        if topic.msgdef is not None and topic.rihs01 is not None:
            conn = self._writer.add_connection(
                topic.name, topic.type_name, msgdef=topic.msgdef, rihs01=topic.rihs01,
                offered_qos_profiles=topic.qos,
            )  # fmt: skip
        else:
            conn = self._writer.add_connection(
                topic.name, topic.type_name, typestore=self.typestore,
                offered_qos_profiles=topic.qos,
            )  # fmt: skip
            topic.rihs01 = conn.digest
        self._connections[topic.name] = conn

    def _close_file(self) -> None:
        """Finish the current file and move it out of its staging directory."""
        writer, self._writer = self._writer, None
        if writer is None:
            return
        index = len(self._files) - 1
        part = self._part_dir(index)
        writer.close()
        (part / f"{part.name}.mcap").replace(self.path / self._file_name(index))
        # rosbags wrote a one-file metadata.yaml in the staging directory: ours is in the bag
        shutil.rmtree(part, ignore_errors=True)

    def _flush_chunk(self) -> None:
        """Write the pending MCAP chunk and hand it to the OS (rosbags internals, 0.11)."""
        storage = getattr(self._writer, "storage", None)
        if storage is None or not hasattr(storage, "close_chunk"):
            return
        if storage.chunk.bio.tell():
            storage.close_chunk()
        storage.bio.flush()
        self._chunk_start = None

    def _pending_bytes(self) -> int:
        storage = getattr(self._writer, "storage", None)
        return storage.chunk.bio.tell() if storage is not None else 0

    # ------------------------------------------------------------ metadata.yaml

    def _metadata_dict(self) -> dict[str, Any]:
        files = [f for f in self._files if f.count or f is self._files[-1]]
        counted = [f for f in files if f.count]
        start = min((f.start for f in counted), default=0)
        end = max((f.end for f in counted), default=0)
        return {
            "rosbag2_bagfile_information": {
                "version": BAG_VERSION,
                "storage_identifier": "mcap",
                "relative_file_paths": [f.path for f in files],
                "duration": {"nanoseconds": max(0, end - start)},
                "starting_time": {"nanoseconds_since_epoch": start},
                "message_count": self.message_count,
                "topics_with_message_count": [
                    {
                        "topic_metadata": {
                            "name": t.name,
                            "type": t.type_name,
                            "serialization_format": "cdr",
                            "offered_qos_profiles": dump_qos_v9(t.qos),
                            "type_description_hash": t.rihs01 or "",
                        },
                        "message_count": self._topic_counts.get(t.name, 0),
                    }
                    for t in self._topics.values()
                ],
                "compression_format": "",
                "compression_mode": "",
                "files": [
                    {
                        "path": f.path,
                        "starting_time": {"nanoseconds_since_epoch": f.start if f.count else 0},
                        "duration": {"nanoseconds": max(0, f.end - f.start) if f.count else 0},
                        "message_count": f.count,
                    }
                    for f in files
                ],
                "custom_data": dict(self.metadata) or None,
                "ros_distro": "kilted",
            }
        }

    def _write_metadata(self, final: bool) -> None:
        """Write metadata.yaml atomically (provisional while the bag is open)."""
        data = self._metadata_dict()
        if not final:
            # for recover: which file is still being written, in its staging directory
            data["rosbag2_bagfile_information"]["custom_data"] = {
                **self.metadata,
                "gearbox_sim.recording_state": "open",
            }
        tmp = self.path / ".metadata.yaml.tmp"
        tmp.write_text(yaml.safe_dump(data, sort_keys=False))
        tmp.replace(self.path / "metadata.yaml")

    # ------------------------------------------------------------ public API

    @property
    def files(self) -> list[Path]:
        """Paths of the bag's MCAP files written so far (complete ones)."""
        done = self._files if self._closed else self._files[:-1]
        return [self.path / f.path for f in done]

    @property
    def closed(self) -> bool:
        return self._closed

    def _check_open(self) -> None:
        if self._failed is not None:
            raise self._failed
        if self._closed:
            raise RecordingError(
                errno.EBADF, f"cannot write bag {str(self.path)!r}: it is closed already"
            )

    def add_topic(
        self,
        topic: str,
        type_name: str,
        qos_profile: str | Qos | list[Qos] | None = None,
        *,
        msgdef: str | None = None,
        rihs01: str | None = None,
    ) -> None:
        """Declare a topic (optional; ``write``/``write_raw`` declare on first use).

        ``qos_profile``: ``"latched"``/``"transient_local"``, ``"reliable"``,
        ``"best_effort"``, rosbags ``Qos`` object(s), or None for the default
        (latched for fault state and description). Give ``msgdef`` (rosbag2
        concatenated .msg text) and ``rihs01`` for types the typestore does not
        know. Messages of latched topics are re-written at the start of each
        split file.
        """
        self._check_open()
        name = absolute_topic(topic, self.namespace)
        known = self._topics.get(name)
        if known is not None:
            if known.type_name != type_name:
                raise ValueError(f"topic {name} is recorded as {known.type_name}, not {type_name}")
            return
        if msgdef is None and type_name not in self.typestore.fielddefs:
            raise ValueError(
                f"message type {type_name} of topic {name} is unknown to the typestore; "
                "give its definition (msgdef) and RIHS01 hash"
            )
        spec = _Topic(
            name, type_name, resolve_qos(name, qos_profile, self.stream_depth), msgdef, rihs01
        )
        try:
            self._connect(spec)
            self._topics[name] = spec
            self._topic_counts[name] = 0
            self._write_metadata(final=False)
        except OSError as error:
            self._failed = recording_error(self.path, "write", error)
            raise self._failed from None

    def write_raw(self, topic: str, type_name: str, stamp_ns: int, data: bytes) -> None:
        """Write one CDR-serialized message (e.g. from rclpy ``serialize_message``).

        ``stamp_ns`` is the bag's log time for the message (ns since the epoch
        of the run's clock). Raises :class:`RecordingError` on a write failure;
        after one, every further call raises it again.
        """
        self._check_open()
        name = absolute_topic(topic, self.namespace)
        if name not in self._topics:
            self.add_topic(name, type_name)
        elif self._topics[name].type_name != type_name:
            raise ValueError(
                f"topic {name} is recorded as {self._topics[name].type_name}, not {type_name}"
            )
        stamp = int(stamp_ns)
        try:
            if self._due_split(stamp):
                # the message itself is the newest of its topic: no need to repeat the old one
                self.split(stamp, skip_topic=name)
            self._write(name, stamp, data)
            if self._topics[name].latched:
                self._latest_latched[name] = (stamp, bytes(data))
            self._maybe_flush(stamp)
        except OSError as error:
            self._failed = recording_error(self.path, "write", error)
            raise self._failed from None

    def write(self, publication: Publication, log_time_ns: int | None = None) -> None:
        """Serialize a ROS-free :class:`Publication` with rosbags and write it.

        ``log_time_ns`` defaults to the publication's stamp (ns).
        """
        data = serialize_publication(publication, self.typestore)
        stamp = publication.stamp_ns if log_time_ns is None else log_time_ns
        self.write_raw(publication.topic, publication.type_name, stamp, data)

    def _write(self, name: str, stamp: int, data: bytes | memoryview) -> None:
        assert self._writer is not None
        self._writer.write(self._connections[name], stamp, data)
        self._files[-1].add(stamp, len(data))
        self._topic_counts[name] += 1
        self.message_count += 1
        if self._chunk_start is None:
            self._chunk_start = stamp

    def _maybe_flush(self, stamp: int) -> None:
        if self._pending_bytes() >= self.chunk_bytes or (
            self._chunk_start is not None and stamp - self._chunk_start >= self.flush_interval_ns
        ):
            self._flush_chunk()

    def _due_split(self, stamp: int) -> bool:
        current = self._files[-1]
        if not current.count:
            return False
        if self.split_duration_ns and stamp - current.start >= self.split_duration_ns:
            return True
        return bool(self.split_size_bytes and current.bytes >= self.split_size_bytes)

    def split(
        self, stamp_ns: int | None = None, rewrite_latched: bool = True, skip_topic: str = ""
    ) -> None:
        """Close the current file and start the next one now.

        The latest message of every latched topic is re-written first in the
        new file (log time ``stamp_ns``, default: that message's own), so the
        new file carries the fault state and description in effect.
        """
        self._check_open()
        try:
            self._close_file()
            self._open_file()
            if rewrite_latched:
                for name, (stamp, data) in self._latest_latched.items():
                    if name == skip_topic:
                        continue
                    self._write(name, stamp if stamp_ns is None else int(stamp_ns), data)
        except OSError as error:
            self._failed = recording_error(self.path, "write", error)
            raise self._failed from None

    def flush(self) -> None:
        """Hand everything written so far to the OS (closes the pending MCAP chunk)."""
        self._check_open()
        try:
            self._flush_chunk()
        except OSError as error:
            self._failed = recording_error(self.path, "write", error)
            raise self._failed from None

    def close(self) -> None:
        """Finish the bag: MCAP summary and footer, final ``metadata.yaml``.

        Idempotent. After a write failure the remaining file is left as it is
        on disk (``gearbox-sim recover`` makes it readable) and the failure is
        raised again.
        """
        if self._closed:
            return
        self._closed = True
        if self._failed is not None:
            writer, self._writer = self._writer, None
            if writer is not None:
                writer.abort()
            raise self._failed
        try:
            self._close_file()
            self._write_metadata(final=True)
        except OSError as error:
            self._failed = recording_error(self.path, "close", error)
            raise self._failed from None

    def abort(self) -> None:
        """Stop writing without finishing the file (what a crash leaves)."""
        self._closed = True
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.abort()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        # close properly on errors and interrupts too: what was written stays readable
        if exc_type is not None and self._failed is not None:
            self.abort()
            return
        self.close()


# ------------------------------------------------------------ ROS-free serialization


def _time(store: Typestore, stamp_ns: int) -> Any:
    cls = store.types["builtin_interfaces/msg/Time"]
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return cls(sec=sec, nanosec=nanosec)


def _field_type(store: Typestore, type_name: str, field: str) -> str:
    """The message type (``pkg/msg/Name``) of a nested-message field, or of its elements."""
    for name, desc in store.fielddefs[type_name][1]:
        if name == field:
            kind = desc[1]
            if isinstance(kind, str):  # (NAME, 'pkg/msg/Name'): a single nested message
                return kind
            element = kind[0][1]  # (ARRAY|SEQUENCE, ((NAME, 'pkg/msg/Name'), count))
            return str(element)
    raise KeyError(f"{type_name} has no field {field!r}")


def build_message(type_name: str, fields: Mapping[str, Any], store: Typestore) -> Any:
    """A rosbags message object from a Publication's field dict.

    Nested messages are field dicts (in lists for sequences, see ``summaries.py``);
    their type is the field's, or the one named under ``"_type"``.
    """
    values = {k: v for k, v in fields.items() if k != "_type"}
    header = values.get("header")
    if isinstance(header, Mapping):
        values["header"] = store.types["std_msgs/msg/Header"](
            stamp=_time(store, header["stamp_ns"]), frame_id=header["frame_id"]
        )
    for name, value in values.items():
        if isinstance(value, Mapping) and name != "header":
            nested = value.get("_type") or _field_type(store, type_name, name)
            values[name] = build_message(nested, value, store)
        elif isinstance(value, list) and value and isinstance(value[0], Mapping):
            values[name] = [
                build_message(v.get("_type") or _field_type(store, type_name, name), v, store)
                for v in value
            ]
    return store.types[type_name](**values)


def serialize_publication(publication: Publication, store: Typestore | None = None) -> bytes:
    """CDR bytes of a Publication (equal to rclpy's up to alignment padding)."""
    store = store or gearbox_typestore()
    message = build_message(publication.type_name, publication.fields, store)
    return bytes(store.serialize_cdr(message, publication.type_name))


def add_split_options(parser: Any) -> None:
    """``--split-duration``, ``--split-size-mb`` and ``--zstd`` on an argparse parser
    or group (``gearbox-sim generate``/``sweep`` and ``gearbox_recorder``)."""
    parser.add_argument(
        "--split-duration", type=float, default=DEFAULT_SPLIT_DURATION,
        help=f"start a new file every S s (default {DEFAULT_SPLIT_DURATION:g}, 0 = never)",
    )  # fmt: skip
    parser.add_argument(
        "--split-size-mb", type=float, default=DEFAULT_SPLIT_SIZE_BYTES / 1e6,
        help=f"or at this size (MB, default {DEFAULT_SPLIT_SIZE_BYTES / 1e6:g}, 0 = never)",
    )  # fmt: skip
    parser.add_argument("--zstd", action="store_true", help="zstd-compress the MCAP chunks")
