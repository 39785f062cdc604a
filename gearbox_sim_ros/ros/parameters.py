"""The node's ROS parameters: names, types, ranges, descriptions (no node logic).

Three groups:

* fixed model parameters (read-only while running: geometry and sampling),
  whose defaults come from the model configuration file (``config_file``), so a
  parameter file only needs what differs from it;
* the live parameters of :data:`gearbox_sim_ros.live_parameters.LIVE_PARAMETERS`
  (operating point, faults, noise), changed while running at the next chunk
  boundary;
* node parameters (pacing, topics, recording).

Names carry their unit where it is not SI (``speed_rpm``, ``module_mm``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
)

from ..live_parameters import LIVE_PARAMETERS, apply_live_values, live_values
from ..model.config import GearboxConfig, Limit, validate
from ..recording.defaults import DEFAULT_SPLIT_DURATION, DEFAULT_SPLIT_SIZE_BYTES
from ..stream import STREAM_HISTORY
from .allowed_paths import DEFAULT_ALLOWED_DIRECTORIES

_TYPES = {
    bool: ParameterType.PARAMETER_BOOL,
    int: ParameterType.PARAMETER_INTEGER,
    float: ParameterType.PARAMETER_DOUBLE,
    str: ParameterType.PARAMETER_STRING,
    list: ParameterType.PARAMETER_STRING_ARRAY,  # of str
}


@dataclass(frozen=True)
class NodeParameter:
    """One declared parameter: its type, default, range and whether it is fixed."""

    name: str
    kind: type  # bool, int, float, str or list (of str)
    default: Any
    description: str
    read_only: bool = False
    low: float | None = None
    high: float | None = None

    def descriptor(self) -> ParameterDescriptor:
        """The ``ParameterDescriptor`` rclpy enforces (range, type, read-only).

        Float ranges have step 0.0: physical sizes take any value in range.
        """
        d = ParameterDescriptor(
            name=self.name,
            type=_TYPES[self.kind],
            description=self.description,
            read_only=self.read_only,
        )
        if self.low is not None and self.high is not None:
            if self.kind is int:
                d.integer_range = [
                    IntegerRange(from_value=int(self.low), to_value=int(self.high), step=1)
                ]
            elif self.kind is float:
                d.floating_point_range = [
                    FloatingPointRange(
                        from_value=float(self.low), to_value=float(self.high), step=0.0
                    )
                ]
        return d


def _field_limit(owner: Any, name: str) -> Limit:
    f = next(f for f in dataclasses.fields(owner) if f.name == name)
    return f.metadata["limit"]


def _shown(value: Any) -> Any:
    """A live value as the node compares it: a number to 12 digits, a choice as it is."""
    return value if isinstance(value, str) else _clean(float(value))


def _clean(value: float) -> float:
    """``0.0018 / 1e-3`` is 1.7999999999999998: show 1.8 (12 significant digits)."""
    return float(f"{value:.12g}")


# fixed model parameters: (name, section path, field, scale to SI, unit text, description)
_FIXED = (
    ("sample_rate", "signal", "sample_rate", 1.0, "Hz", "output sample rate of every signal"),
    ("radians_per_step", "numerics", "radians_per_step", 1.0, "rad",
     "accuracy target of the integrator: |lambda| dt of the model's stiffest mode"),
    ("seed", "signal", "seed", 1, "", "seed of the measurement noise generator"),
    ("accuracy_grade", "manufacturing", "accuracy_grade", 1, "",
     "ISO 1328 accuracy grade of the drawn pitch errors and runout"),
    ("manufacturing_seed", "manufacturing", "seed", 1, "",
     "seed of the drawn pitch errors and runout"),
    ("pinion_teeth", "pinion", "teeth", 1, "", "number of pinion (driving gear) teeth"),
    ("gear_teeth", "gear", "teeth", 1, "", "number of driven gear teeth"),
    ("module_mm", "gears", "module", 1e-3, "mm", "gear module"),
    ("pressure_angle_deg", "gears", "pressure_angle_deg", 1.0, "deg", "pressure angle"),
    ("pinion_face_width_mm", "pinion", "face_width", 1e-3, "mm", "pinion face width"),
    ("gear_face_width_mm", "gear", "face_width", 1e-3, "mm", "driven gear face width"),
)


def _fixed_owner(config: GearboxConfig, section: str) -> Any:
    return {
        "signal": config.signal,
        "numerics": config.numerics,
        "gears": config.gears,
        "pinion": config.gears.pinion,
        "gear": config.gears.gear,
        "manufacturing": config.manufacturing,
    }[section]


def model_parameters(config: GearboxConfig) -> list[NodeParameter]:
    """Fixed and live model parameters, with defaults and ranges from ``config``."""
    params: list[NodeParameter] = []
    for name, section, field, scale, unit, text in _FIXED:
        owner = _fixed_owner(config, section)
        lim = _field_limit(type(owner), field)
        value = getattr(owner, field)
        kind = int if lim.integer else float
        default = int(value) if kind is int else _clean(value / scale)
        unit_text = f" [{unit}]" if unit else ""
        params.append(
            NodeParameter(
                name, kind, default,
                f"{text}{unit_text}; fixed while running (set at start)",
                read_only=True, low=lim.low / scale, high=lim.high / scale,
            )
        )  # fmt: skip
    params.append(
        NodeParameter(
            "ideal", bool, bool(config.manufacturing.ideal),
            "true: the paper's perfect teeth (no pitch errors, no runout); false: errors drawn "
            "within ISO 1328 (accuracy_grade, manufacturing_seed); fixed while running",
            read_only=True,
        )
    )
    current = live_values(config)
    for p in LIVE_PARAMETERS.values():
        live = "live: applies at the next chunk boundary"
        if not p.numeric:
            allowed = f" ({', '.join(p.choices)})" if p.choices else ""
            params.append(
                NodeParameter(p.name, p.value_type, current[p.name],
                              f"{p.description}{allowed}; {live}")
            )  # fmt: skip
            continue
        # geometry is fixed, so the combination limits are known ranges here (the
        # widest over the members a fault can be put on; the node checks the one in effect)
        lim = p.widest_limit(config)
        value = current[p.name]
        unit_text = f" [{p.unit}]" if p.unit else ""
        params.append(
            NodeParameter(
                p.name, p.value_type, int(value) if p.integer else _clean(value),
                f"{p.description}{unit_text}; {live}",
                low=lim.low, high=_clean(lim.high),
            )
        )  # fmt: skip
    return params


def node_parameters() -> list[NodeParameter]:
    """Parameters of the node itself (pacing, labelling, recording)."""
    return [
        NodeParameter(
            "chunk_duration", float, 0.1,
            "duration of one published chunk (s); fixed while running",
            read_only=True, low=0.001, high=10.0,
        ),
        NodeParameter(
            "rate_factor", float, 1.0,
            "simulated seconds per wall-clock second: 1 = real time, 0 = as fast as "
            "possible; anything but 1 also publishes /clock (use_sim_time for consumers). "
            "With use_sim_time the node follows an external /clock instead: keep 1",
            read_only=True, low=0.0, high=1000.0,
        ),
        NodeParameter(
            "max_lag", float, 1.0,
            "when publishing falls behind its schedule by more than this (s), the schedule "
            "restarts from now (chunks counted as skipped) instead of catching up",
            read_only=True, low=0.0, high=3600.0,
        ),
        NodeParameter(
            "history_duration", float, STREAM_HISTORY,
            "keep-last history of the stream topics (s of chunks)",
            read_only=True, low=0.1, high=600.0,
        ),
        NodeParameter(
            "fault_period", float, 1.0,
            "interval of the periodic fault-state repeat (s of simulated time, 0 = on change only)",
            read_only=True, low=0.0, high=3600.0,
        ),
        NodeParameter(
            "diagnostics_period", float, 1.0,
            "interval of /diagnostics (s of wall-clock time)",
            read_only=True, low=0.1, high=60.0,
        ),
        NodeParameter(
            "wait_for_subscribers", int, 0,
            "before sample 0, wait (at most 30 s) until the gearbox/* topics have this many "
            "matched subscriptions in all, so they get the run from its first chunk (0 = no wait)",
            read_only=True, low=0, high=1000,
        ),
        NodeParameter(
            "warmup", float, 0.1,
            "model time simulated and discarded before sample 0 (s)",
            read_only=True, low=0.0, high=10.0,
        ),
        NodeParameter(
            "channel_stats", bool, True,
            "publish gearbox/stats (ChannelStats: RMS, peak, kurtosis, crest per channel) "
            "with every accel chunk", read_only=True,
        ),
        NodeParameter(
            "preview_rate", float, 200.0,
            "points per second of gearbox/preview (SignalPreview: min/max/mean/RMS per "
            "channel over each bin of sample_rate/preview_rate samples; 0 = off)",
            read_only=True, low=0.0, high=10000.0,
        ),
        NodeParameter(
            "accel_sample_format", str, "float32",
            "precision of the gearbox/accel samples: float32 (in SignalChunk.data) or float64 "
            "(in data64, twice the bytes); recorded in SignalChunk.sample_format",
            read_only=True,
        ),
        NodeParameter(
            "foxglove_port", int, -1,
            "serve gearbox/stats, gearbox/preview and gearbox/fault_state to Foxglove over its "
            "WebSocket protocol on this TCP port (-1 = off, 0 = any free port; see the log)",
            read_only=True, low=-1, high=65535,
        ),
        NodeParameter(
            "foxglove_host", str, "127.0.0.1",
            "address the Foxglove WebSocket server binds (loopback unless asked otherwise)",
            read_only=True,
        ),
        NodeParameter(
            "frame_prefix", str, "",
            "root frame, prefix of the frame ids (<prefix>/sensor1, <prefix>/pinion, ...); "
            "empty = from the namespace: gearbox in /, line1/gearbox in /line1",
            read_only=True,
        ),
        NodeParameter(
            "config_file", str, "",
            "model configuration YAML (empty = the built-in paper gearbox); fixed while running",
            read_only=True,
        ),
        NodeParameter(
            "scenario_file", str, "",
            "fault scenario YAML started at the next chunk boundary (at start, or when set)",
        ),
        NodeParameter(
            "profile", str, "",
            "speed/load profile run inside the kernel from the next chunk boundary (at start, "
            "or when set), NAME:KEY=VALUE,... with NAME run-up, coast-down, fluctuation or "
            "load-steps (e.g. run-up:from_rpm=300,to_rpm=3000,duration=2); empty = none",
        ),
        NodeParameter(
            "speed_ramp_rate_rpm_s", float, 1000.0,
            "how fast a set of speed_rpm (or a scenario's set) moves the motor's set-point "
            "(rpm/s, ramped inside the kernel; 0 = at once)",
            read_only=True, low=0.0, high=1e6,
        ),
        NodeParameter(
            "record", bool, False,
            "record every published message to a new bag in record_directory while true",
        ),
        NodeParameter(
            "record_directory", str, ".",
            "directory in which each recording creates its bag directory "
            "(inside allowed_directories)",
        ),
        NodeParameter(
            "allowed_directories", list, list(DEFAULT_ALLOWED_DIRECTORIES),
            "the only directories (and below) where record_directory, scenario_file and the "
            "load_scenario/start_recording services may read or write; relative to the "
            "working directory at start, symlinks and .. resolved; fixed while running",
            read_only=True,
        ),
        NodeParameter(
            "record_split_duration", float, DEFAULT_SPLIT_DURATION,
            "start a new bag file after this duration (s, 0 = never)", low=0.0, high=1e6,
        ),
        NodeParameter(
            "record_split_size_bytes", int, DEFAULT_SPLIT_SIZE_BYTES,
            "start a new bag file after this size (bytes, 0 = never)", low=0, high=2**62,
        ),
    ]  # fmt: skip


def config_from_parameters(config: GearboxConfig, values: dict[str, Any]) -> GearboxConfig:
    """``config`` with the fixed and live model parameter ``values`` applied, validated.

    Raises :class:`~gearbox_sim_ros.model.config.ConfigError` naming the problem.
    """
    gears = config.gears
    pinion, gear, signal = gears.pinion, gears.gear, config.signal
    sections: dict[str, dict[str, Any]] = {}
    for name, section, field, scale, _unit, _text in _FIXED:
        if name in values:
            value = values[name]
            # integer parameters (teeth, seed) have scale 1; floats are scaled to SI
            sections.setdefault(section, {})[field] = (
                float(value) * scale if isinstance(value, float) else int(value)
            )
    pinion = dataclasses.replace(pinion, **sections.get("pinion", {}))
    gear = dataclasses.replace(gear, **sections.get("gear", {}))
    gears = dataclasses.replace(gears, pinion=pinion, gear=gear, **sections.get("gears", {}))
    signal = dataclasses.replace(signal, **sections.get("signal", {}))
    numerics = dataclasses.replace(config.numerics, **sections.get("numerics", {}))
    manufacturing = dataclasses.replace(
        config.manufacturing, **sections.get("manufacturing", {})
    )
    if "ideal" in values:
        manufacturing = dataclasses.replace(manufacturing, ideal=values["ideal"])
    fixed = dataclasses.replace(config, gears=gears, signal=signal, numerics=numerics,
                                manufacturing=manufacturing)  # fmt: skip
    validate(fixed)
    current = live_values(fixed)
    # only what differs: 1.8 mm would otherwise turn 0.0018 m into 0.0018000000000000002 m
    live = {
        k: v
        for k, v in values.items()
        if k in LIVE_PARAMETERS and _shown_value(current[k]) != _shown_value(v)
    }
    return apply_live_values(fixed, live) if live else fixed


def _shown_value(value: Any) -> Any:
    """A live value as the node shows it: floats rounded to 12 digits, others as they are."""
    return _clean(value) if isinstance(value, float) else value


def live_parameter_values(config: GearboxConfig) -> dict[str, Any]:
    """Live parameter values of ``config`` as the node shows them (rounded to 12 digits)."""
    return {k: _shown_value(v) for k, v in live_values(config).items()}


def changed_live_values(config: GearboxConfig, values: dict[str, Any]) -> dict[str, Any]:
    """The entries of ``values`` that differ from ``config`` (as the node shows it)."""
    current = live_parameter_values(config)
    return {k: v for k, v in values.items() if current.get(k) != _shown_value(v)}
