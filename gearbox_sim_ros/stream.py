"""What the simulator publishes, as plain data: topics, stamps and message fields.

This module imports nothing of ROS. The live node (``ros/``) turns these
records into rclpy messages; the offline generator (``recording/``) turns the
same records into rosbags messages, so a bag written offline holds exactly
what the node would have published for the same configuration and seed.

A record is ``Publication(topic, type_name, stamp_ns, fields)``; ``fields``
maps message field names to values, with ``header`` given as
``{"stamp_ns": int, "frame_id": str}`` and numeric arrays as numpy arrays.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import __version__
from .live_parameters import LIVE_PARAMETERS, active_faults, si_value
from .model.config import ConfigError, GearboxConfig
from .model.geometry import GearPairGeometry, characteristic_frequencies
from .model.manufacturing import gear_train_tooth_errors
from .model.simulator import ACCEL_CHANNELS, MESH_CHANNELS, MESH_UNITS, SimulationChunk

# topic names, relative so a namespace (e.g. __ns:=/rig1) moves them all
TOPIC_ACCEL = "gearbox/accel"
TOPIC_MESH = "gearbox/mesh"
TOPIC_TACHO = "gearbox/tacho"
TOPIC_FAULT = "gearbox/fault_state"
TOPIC_DESCRIPTION = "gearbox/description"
TOPIC_OPERATING = "gearbox/operating_point"

SIGNAL_CHUNK = "gearbox_sim_msgs/msg/SignalChunk"
FAULT_STATE = "gearbox_sim_msgs/msg/FaultState"
GEARBOX_DESCRIPTION = "gearbox_sim_msgs/msg/GearboxDescription"
OPERATING_POINT = "gearbox_sim_msgs/msg/OperatingPoint"

LAYOUT_CHANNEL_MAJOR = 0  # SignalChunk.LAYOUT_CHANNEL_MAJOR
LAYOUT_INTERLEAVED = 1  # SignalChunk.LAYOUT_INTERLEAVED

SAMPLE_FLOAT32 = 0  # SignalChunk.SAMPLE_FLOAT32: the samples are in data
SAMPLE_FLOAT64 = 1  # SignalChunk.SAMPLE_FLOAT64: the samples are in data64
#: the choices of the accelerometer chunks' precision (accel_sample_format)
SAMPLE_FORMATS = {"float32": SAMPLE_FLOAT32, "float64": SAMPLE_FLOAT64}
_SAMPLE_DTYPES = {SAMPLE_FLOAT32: np.float32, SAMPLE_FLOAT64: np.float64}

#: how far (s of chunks) a slow reliable subscriber may lag behind by default; the
#: node's history_duration parameter, and what bags record as the offered QoS depth
STREAM_HISTORY = 5.0

TACHO_CHANNELS = ("pinion_angle", "tacho")
TACHO_UNITS = ("rad", "1")


def chunk_samples(msg: Any) -> np.ndarray:
    """The samples of a ``SignalChunk`` as a (channels, samples) array.

    float32, or float64 when ``sample_format`` says so (a chunk without the
    field, recorded before it existed, is float32). Honours ``layout``
    (channel-major or interleaved). Works on rclpy messages, on
    rosbags-deserialized ones and on :class:`Publication` fields alike (a
    mapping); the result is a view where the layout allows, so do not write to it.

    >>> from types import SimpleNamespace
    >>> m = SimpleNamespace(channel_names=["a", "b"], samples_per_channel=3,
    ...                     layout=LAYOUT_INTERLEAVED, data=np.arange(6, dtype=np.float32))
    >>> chunk_samples(m).tolist()
    [[0.0, 2.0, 4.0], [1.0, 3.0, 5.0]]
    >>> m = SimpleNamespace(channel_names=["a"], samples_per_channel=2, layout=0,
    ...                     sample_format=SAMPLE_FLOAT64, data=np.zeros(0, np.float32),
    ...                     data64=np.array([0.1, 0.2]))
    >>> chunk_samples(m).tolist(), chunk_samples(m).dtype.name
    ([[0.1, 0.2]], 'float64')
    """
    def field(name: str, default: Any = None) -> Any:
        return msg.get(name, default) if isinstance(msg, dict) else getattr(msg, name, default)

    n = int(field("samples_per_channel"))
    channels = len(field("channel_names"))
    sample_format = int(field("sample_format", SAMPLE_FLOAT32))
    dtype = _SAMPLE_DTYPES.get(sample_format)
    if dtype is None:
        raise ValueError(
            f"SignalChunk sample_format = {sample_format} is unknown: allowed "
            f"{SAMPLE_FLOAT32} (float32) or {SAMPLE_FLOAT64} (float64)"
        )
    raw = field("data64" if sample_format == SAMPLE_FLOAT64 else "data")
    if isinstance(raw, list | tuple):  # a plain list (e.g. a field dict built by hand)
        raw = np.asarray(raw, dtype=np.uint8 if sample_format == SAMPLE_FLOAT64 else dtype)
    data = np.frombuffer(raw, dtype)
    if data.size != n * channels:
        raise ValueError(
            f"SignalChunk holds {data.size} values, expected {channels} channels x {n} samples"
        )
    if int(field("layout")) == LAYOUT_INTERLEAVED:
        return data.reshape(n, channels).T
    return data.reshape(channels, n)


def sample_format_code(name: str, value: str) -> int:
    """The ``sample_format`` of a precision named ``float32`` or ``float64``.

    Raises :class:`ConfigError` naming the parameter otherwise.
    """
    if value not in SAMPLE_FORMATS:
        raise ConfigError(
            f"{name} = {value!r} is not a sample format: allowed 'float32' or 'float64'"
        )
    return SAMPLE_FORMATS[value]


def accel_frames(frame_prefix: str = "gearbox") -> tuple[str, ...]:
    """One frame per accelerometer, e.g. ``gearbox/sensor1``."""
    return tuple(f"{frame_prefix}/{name.rsplit('_', 1)[0]}" for name in ACCEL_CHANNELS)


def stream_depth(chunk_duration: float, history_duration: float = STREAM_HISTORY) -> int:
    """Keep-last depth of the signal topics: the chunks of ``history_duration`` s (>= 10)."""
    return max(10, math.ceil(round(history_duration / chunk_duration, 9)))


@dataclass(frozen=True)
class Publication:
    """One message to publish (or record) on one topic."""

    topic: str
    type_name: str
    stamp_ns: int
    fields: dict[str, Any]


@dataclass(frozen=True)
class FaultLabel:
    """The fault state in effect, as published on ``gearbox/fault_state``."""

    id: int
    label: str
    effective_sample_index: int
    stamp_ns: int


def sample_stamp_ns(start_ns: int, sample_index: int, sample_rate: float) -> int:
    """Stamp of a sample: start time plus index over rate, exact in integers."""
    return start_ns + round(sample_index * 1e9 / sample_rate)


def fault_label_text(config: GearboxConfig) -> str:
    """A short human label such as ``spall 2.0x20.0x1.0mm@tooth0 + crack 60deg``."""
    spall = config.fault.spall
    crack = config.fault.crack
    parts = []
    if spall.active:
        parts.append(
            f"spall {spall.length * 1e3:.1f}x{spall.width * 1e3:.1f}x{spall.depth * 1e3:.1f}mm"
            # the pinion's spall keeps its label; one on the gear says so
            f"@{'' if spall.gear == 'pinion' else spall.gear + '_'}tooth{spall.tooth}"
        )
    if crack.active:
        parts.append(f"crack {crack.angle_deg:g}deg")
    bearing = config.fault.bearing
    if bearing.active:
        parts.append(
            f"bearing{bearing.bearing} {bearing.kind} {bearing.width * 1e3:g}x"
            f"{bearing.depth * 1e3:g}mm@{bearing.angle_deg:g}deg"
        )
    # a fault without its own wording here is named as in the configuration
    parts.extend(
        name.replace("_", " ")
        for name in active_faults(config)
        if name not in ("spall", "crack", "bearing")
    )
    return " + ".join(parts) if parts else "healthy"


def _header(stamp_ns: int, frame_id: str) -> dict[str, Any]:
    return {"stamp_ns": int(stamp_ns), "frame_id": frame_id}


def _signal_fields(
    stamp_ns: int,
    frame_id: str,
    first_sample_index: int,
    sample_rate: float,
    names: tuple[str, ...],
    units: tuple[str, ...],
    frames: tuple[str, ...],
    columns: Sequence[np.ndarray] | np.ndarray,
    fault_id: int,
    sample_format: int = SAMPLE_FLOAT32,
) -> dict[str, Any]:
    # channel-major in one pass: each column is converted straight into its row (no
    # per-column float32 copies to concatenate afterwards)
    dtype = _SAMPLE_DTYPES[sample_format]
    data = np.empty((len(columns), len(columns[0])), dtype=dtype)
    for row, column in zip(data, columns, strict=True):
        row[...] = column
    empty32, empty64 = np.empty(0, np.float32), np.empty(0, np.uint8)
    return {
        "header": _header(stamp_ns, frame_id),
        "first_sample_index": int(first_sample_index),
        "sample_rate": float(sample_rate),
        "samples_per_channel": int(len(columns[0])),
        "channel_names": list(names),
        "channel_units": list(units),
        "channel_frames": list(frames),
        "layout": LAYOUT_CHANNEL_MAJOR,
        "fault_id": int(fault_id),
        "sample_format": int(sample_format),
        "data": data.reshape(-1) if sample_format == SAMPLE_FLOAT32 else empty32,
        # float64 samples travel as their bytes (SignalChunk.msg says why)
        "data64": data.reshape(-1).astype("<f8").view(np.uint8)
        if sample_format == SAMPLE_FLOAT64 else empty64,
    }


def chunk_publications(
    chunk: SimulationChunk,
    start_ns: int,
    fault_id: int,
    frame_prefix: str = "gearbox",
    accel_sample_format: int = SAMPLE_FLOAT32,
) -> list[Publication]:
    """The three signal messages of one simulated chunk (accel, mesh, tacho).

    ``accel_sample_format``: precision of the accelerometer samples
    (``SAMPLE_FLOAT32`` or ``SAMPLE_FLOAT64``); mesh and tacho are float32.
    """
    stamp = sample_stamp_ns(start_ns, chunk.first_sample_index, chunk.sample_rate)
    frames = accel_frames(frame_prefix)
    body = f"{frame_prefix}/pinion"
    accel = _signal_fields(
        stamp, frame_prefix, chunk.first_sample_index, chunk.sample_rate,
        ACCEL_CHANNELS, ("m/s^2",) * len(ACCEL_CHANNELS), frames,
        chunk.accel.T, fault_id, accel_sample_format,
    )  # fmt: skip
    mesh = _signal_fields(
        stamp, body, chunk.first_sample_index, chunk.sample_rate,
        MESH_CHANNELS, MESH_UNITS, (body,) * len(MESH_CHANNELS),
        [chunk.mesh_force, chunk.mesh_stiffness, chunk.transmission_error], fault_id,
    )  # fmt: skip
    tacho = _signal_fields(
        stamp, body, chunk.first_sample_index, chunk.sample_rate,
        TACHO_CHANNELS, TACHO_UNITS, (body,) * len(TACHO_CHANNELS),
        [chunk.pinion_angle, chunk.tacho], fault_id,
    )  # fmt: skip
    return [
        Publication(TOPIC_ACCEL, SIGNAL_CHUNK, stamp, accel),
        Publication(TOPIC_MESH, SIGNAL_CHUNK, stamp, mesh),
        Publication(TOPIC_TACHO, SIGNAL_CHUNK, stamp, tacho),
    ]


def fault_publication(
    config: GearboxConfig, label: FaultLabel, frame_prefix: str = "gearbox"
) -> Publication:
    """The fault state message (SI units; see FaultState.msg)."""
    spall = config.fault.spall
    crack = config.fault.crack
    bearing = config.fault.bearing
    fields = {
        "header": _header(label.stamp_ns, f"{frame_prefix}/pinion"),
        "id": int(label.id),
        "label": label.label,
        "effective_sample_index": int(label.effective_sample_index),
        "spall_length": spall.length,
        "spall_width": spall.width,
        "spall_depth": spall.depth,
        "spall_position": spall.position,
        "spall_tooth": int(spall.tooth),
        "crack_angle": math.radians(crack.angle_deg),
        "crack_initial_angle": math.radians(crack.initial_angle_deg),
        "bearing_defect": bearing.kind if bearing.active else "none",
        "bearing_defect_bearing": int(bearing.bearing),
        "bearing_defect_width": bearing.width if bearing.active else 0.0,
        "bearing_defect_depth": bearing.depth if bearing.active else 0.0,
        "bearing_defect_angle": math.radians(bearing.angle_deg),
        "bearing_defect_slip": bearing.slip,
        "faults": _named_values(config, "fault"),
        "pinion_speed": config.operating.pinion_speed,
        "load_torque": config.operating.load_torque,
        "noise_std": config.signal.noise_std,
    }
    return Publication(TOPIC_FAULT, FAULT_STATE, label.stamp_ns, fields)


def gear_train_fields(config: GearboxConfig) -> dict[str, Any]:
    """The description's gear-train and manufacturing fields (see GearboxDescription.msg)."""
    stages = (*config.upstream_stages, config.gears)
    shafts = [config.operating.speed_rpm / 60.0]
    for stage in stages:
        shafts.append(shafts[-1] * stage.pinion.teeth / stage.gear.teeth)
    errors = gear_train_tooth_errors(config)
    made = config.manufacturing
    return {
        "stage_pinion_teeth": np.array([s.pinion.teeth for s in stages], dtype=np.uint32),
        "stage_gear_teeth": np.array([s.gear.teeth for s in stages], dtype=np.uint32),
        "stage_modules": np.array([s.module for s in stages], dtype=np.float64),
        "stage_mesh_frequencies": np.array(
            [s.pinion.teeth * f for s, f in zip(stages, shafts, strict=False)], dtype=np.float64
        ),
        "shaft_frequencies": np.array(shafts, dtype=np.float64),
        "manufacturing_ideal": bool(made.ideal),
        "accuracy_grade": int(made.accuracy_grade),
        "manufacturing_seed": int(made.seed),
        "pitch_deviations": np.concatenate(
            [np.concatenate([e.pinion_pitch, e.gear_pitch]) for e in errors]
        ),
        "eccentricities": np.array(
            [v for e in errors for v in (e.pinion_eccentricity, e.gear_eccentricity)],
            dtype=np.float64,
        ),
        "eccentricity_phases": np.array(
            [v for e in errors for v in (e.pinion_eccentricity_phase, e.gear_eccentricity_phase)],
            dtype=np.float64,
        ),
    }


def _named_values(config: GearboxConfig, kind: str) -> list[dict[str, Any]]:
    """The registry's parameters of ``kind`` as NamedValue fields, SI values."""
    out = []
    for p in LIVE_PARAMETERS.values():
        if (p.kind == "fault") != (kind == "fault"):
            continue
        value, unit = si_value(config, p)
        # a NamedValue (the field's type)
        out.append({"name": p.config_path.removeprefix("fault."), "value": value, "unit": unit})
    return out


@dataclass(frozen=True)
class OperatingLabel:
    """When the operating point in effect started (sample index and stamp)."""

    effective_sample_index: int
    stamp_ns: int


def operating_publication(
    config: GearboxConfig, label: OperatingLabel, frame_prefix: str = "gearbox"
) -> Publication:
    """The operating-point message (SI units; see OperatingPoint.msg)."""
    fields = {
        "header": _header(label.stamp_ns, f"{frame_prefix}/pinion"),
        "effective_sample_index": int(label.effective_sample_index),
        "pinion_speed": config.operating.pinion_speed,
        "load_torque": config.operating.load_torque,
        "noise_std": config.signal.noise_std,
        "values": _named_values(config, "operating"),
    }
    return Publication(TOPIC_OPERATING, OPERATING_POINT, label.stamp_ns, fields)


def description_publication(
    config: GearboxConfig, stamp_ns: int, frame_prefix: str = "gearbox"
) -> Publication:
    """The latched gearbox description: geometry, frequencies, channels."""
    geometry = GearPairGeometry.from_config(config.gears)
    freqs = characteristic_frequencies(config)
    fields = {
        "header": _header(stamp_ns, frame_prefix),
        "config_yaml": config.to_yaml(),
        "pinion_teeth": config.gears.pinion.teeth,
        "gear_teeth": config.gears.gear.teeth,
        "module": config.gears.module,
        "pressure_angle": config.gears.pressure_angle,
        "contact_ratio": geometry.contact_ratio,
        "sample_rate": config.signal.sample_rate,
        "frequency_names": list(freqs),
        "frequencies": np.array(list(freqs.values()), dtype=np.float64),
        "accel_channel_names": list(ACCEL_CHANNELS),
        "accel_channel_frames": list(accel_frames(frame_prefix)),
        "software_version": __version__,
        **gear_train_fields(config),
    }
    return Publication(TOPIC_DESCRIPTION, GEARBOX_DESCRIPTION, stamp_ns, fields)
