"""The live-parameter registry: the values a user may change while the model runs.

There is one declaration per parameter, and it is the configuration field
itself (``model/config.py``): its ``_limit`` (range and SI unit), ``_choice``
or ``_switch`` metadata and its ``doc``. This module derives from them, for
every consumer, one :class:`LiveParameter` each:

* every field of :class:`~gearbox_sim_ros.model.config.OperatingPoint`
  (kind ``"operating"``: a change does not start a new fault state);
* every field of every dataclass in
  :class:`~gearbox_sim_ros.model.config.FaultConfig` (kind ``"fault"``), named
  ``<fault>_<field>`` with ``<fault>`` the dataclass's name in snake case
  without ``_fault`` (``SpallFault.length``: ``spall_length_mm``,
  ``BearingDefect.width``: ``bearing_defect_width_mm``; a field ``kind`` is
  the fault's own name, ``bearing_defect``);
* ``signal.noise_std`` and the fields marked ``live=True`` elsewhere (kind
  ``"signal"``).

A field needs its type and range: ``_limit`` for a number, ``_choice`` (or a
plain ``str`` field checked by ``validate``) for text, ``_switch`` (or a plain
``bool``) for true/false; a number without ``_limit`` is refused at import.

Names carry their unit where it is not SI or not plain: a length in m is a
live parameter in mm (``_mm``, scale 1e-3), a torque in N m gets ``_nm``, a
name already ending in its unit (``angle_deg``, ``speed_rpm``) keeps it; a
field's ``name=`` metadata overrides the derived name. So a new fault
dataclass added to ``FaultConfig`` becomes node parameters with descriptors,
CLI flags, scenario keys, sweep keys and FaultState entries with no other edit.

The consumers: :mod:`gearbox_sim_ros.ros.parameters` (node parameters and
descriptors), :mod:`gearbox_sim_ros.commands._options` and ``commands/sweep``
(CLI flags), :mod:`gearbox_sim_ros.scenario` (scenario keys, live-set
validation), :mod:`gearbox_sim_ros.recording.sweep` (case keys),
:mod:`gearbox_sim_ros.stream` (FaultState) and the dashboard's controls.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .model.config import (
    TOOTH_FAULT_GEARS,
    ConfigError,
    FaultConfig,
    GearboxConfig,
    Limit,
    validate,
)

#: kinds of live parameter; only a change of a "fault" one starts a new fault state
KINDS = ("operating", "fault", "signal")

# unit of the config field -> (suffix of the live name, scale to SI, unit shown)
_UNIT_NAMES: dict[str, tuple[str, float, str]] = {
    "m": ("_mm", 1e-3, "mm"),
    "N m": ("_nm", 1.0, "N m"),
}
_UNIT_SUFFIXES = ("_deg", "_rpm", "_mm", "_hz", "_nm", "_pct")


@dataclass(frozen=True)
class LiveParameter:
    """One live parameter: where it lives in the config, its type and its scale to SI.

    ``section`` is the path of the dataclass holding it (``("fault",
    "spall")``); ``field`` its field there. ``value_type`` is ``float``,
    ``int``, ``bool`` or ``str`` (then ``choices`` lists the allowed values).
    """

    name: str
    section: tuple[str, ...]
    field: str
    scale: float  # SI value = parameter value * scale (numbers only)
    unit: str
    description: str
    kind: str  # one of KINDS
    value_type: type = float
    choices: tuple[str, ...] = ()
    si_limit: Limit | None = None

    @property
    def integer(self) -> bool:
        return self.value_type is int

    @property
    def numeric(self) -> bool:
        return self.value_type in (int, float)

    @property
    def config_path(self) -> str:
        """Dotted path of the field in the configuration (``fault.spall.length``)."""
        return ".".join((*self.section, self.field))

    @property
    def fault(self) -> str | None:
        """The fault (``FaultConfig`` field) this parameter belongs to, if any."""
        return self.section[1] if self.kind == "fault" else None

    def limit(self, config: GearboxConfig | None = None) -> Limit:
        """Allowed range in the parameter's own unit, from the config's limits.

        With ``config``, the range its geometry enforces (spall tooth up to the
        teeth - 1 of the member ``config.fault.spall.gear`` names, spall width up
        to the contact width). Only for numeric parameters.
        """
        if self.si_limit is None:
            raise TypeError(f"{self.name} is not a number: it has no range")
        lim = self.si_limit
        high = lim.high
        bound = _GEOMETRY_BOUNDS.get((self.section, self.field))
        if config is not None and bound is not None:
            high = min(high, bound(config))
        return Limit(lim.low / self.scale, high / self.scale, self.unit, lim.integer)

    def widest_limit(self, config: GearboxConfig) -> Limit:
        """The range over every member (pinion, gear) the parameter's fault can be
        on, for the node's descriptor: ROS checks a set against it before the node
        sees it, and a set may change the member too (``spall_gear``), or an
        earlier one may have. The node then checks the member in effect
        (:meth:`limit`). A parameter whose section has no member: :meth:`limit`."""
        section: Any = config
        for name in self.section:
            section = getattr(section, name)
        if not hasattr(section, "gear"):
            return self.limit(config)
        limits = [
            self.limit(_replace_at(config, self.section, {"gear": member}))
            for member in TOOTH_FAULT_GEARS
        ]
        widest = max(limits, key=lambda lim: lim.high)
        return Limit(min(lim.low for lim in limits), widest.high, widest.unit, widest.integer)

    def allowed(self, config: GearboxConfig | None = None) -> str:
        """The allowed values as the error messages say them."""
        if self.value_type is str:
            return "allowed values are " + ", ".join(self.choices)
        if self.value_type is bool:
            return "allowed values are true, false"
        lim = self.limit(config)
        return f"allowed {lim.low:g} <= value <= {lim.high:g} {self.unit}".rstrip()

    def to_si(self, value: Any) -> Any:
        """The config field's value for a (checked) live value."""
        if self.value_type is float:
            return float(value) * self.scale
        if self.value_type is int:
            return int(value)
        return value

    def from_si(self, value: Any) -> Any:
        if self.value_type is float:
            return value / self.scale
        if self.value_type is int:
            return int(value)
        return value

    def check_type(self, value: Any, shown_value: str) -> None:
        """Raise :class:`ConfigError` unless ``value`` has this parameter's type."""
        if self.numeric:
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ConfigError(
                    f"{self.name} = {shown_value} has the wrong type: expected a number"
                )
            if self.integer and not float(value).is_integer():
                raise ConfigError(f"{self.name} = {shown_value} must be an integer")
        elif self.value_type is bool:
            if not isinstance(value, bool):
                raise ConfigError(
                    f"{self.name} = {shown_value} has the wrong type: expected true or false"
                )
        elif not isinstance(value, str):
            raise ConfigError(f"{self.name} = {shown_value} has the wrong type: expected text")


# fields outside the operating point and the faults that are live parameters too
# (besides those marked live=True)
_LIVE_FIELDS = {("signal", "noise_std"): "accelerometer noise (std)"}

# limits a live parameter has from the (fixed) geometry, in SI units
_GEOMETRY_BOUNDS: dict[tuple[tuple[str, ...], str], Callable[[GearboxConfig], float]] = {
    # the teeth of the member the spall is on (spall.gear: pinion or gear)
    (("fault", "spall"), "tooth"): lambda c: getattr(c.gears, c.fault.spall.gear).teeth - 1,
    (("fault", "spall"), "width"): lambda c: c.gears.contact_width,
    # one bearing per shaft
    (("fault", "bearing"), "bearing"): lambda c: len(c.upstream_stages) + 2,
}


def _derived_name(prefix: str, field: dataclasses.Field, unit: str) -> tuple[str, float, str]:
    override = field.metadata.get("live_name")
    suffix, scale, shown_unit = _UNIT_NAMES.get(unit, ("", 1.0, unit))
    base = prefix + field.name
    if base.endswith(_UNIT_SUFFIXES):
        suffix = ""
    return (override if override is not None else base + suffix), scale, shown_unit


def fault_prefix(owner: type) -> str:
    """The live-name prefix of a fault dataclass: its class name in snake case
    without ``_fault`` (``SpallFault``: ``spall``, ``ToothCrackFault``:
    ``tooth_crack``, ``BearingDefect``: ``bearing_defect``)."""
    snake = re.sub(r"(?<!^)(?=[A-Z])", "_", owner.__name__).lower()
    return snake.removesuffix("_fault")


def _parameter(
    section: tuple[str, ...], field: dataclasses.Field, kind: str, prefix: str
) -> LiveParameter:
    meta: Mapping[str, Any] = field.metadata
    if prefix and field.name == "kind" and "live_name" not in meta:
        # a fault's kind is named as the fault itself: bearing_defect = outer
        meta = {**meta, "live_name": prefix.rstrip("_")}
    generated = f"{' '.join(section[1:] or section)} {field.name.replace('_', ' ')}"
    doc = meta.get("doc") or _LIVE_FIELDS.get((section[0], field.name)) or generated
    if "limit" in meta:
        lim: Limit = meta["limit"]
        name, scale, unit = _derived_name(prefix, field, lim.unit)
        value_type: type = int if lim.integer else float
        return LiveParameter(name, section, field.name, scale, unit, doc, kind, value_type,
                             si_limit=lim)  # fmt: skip
    if "choices" in meta:
        name = meta.get("live_name", prefix + field.name)
        return LiveParameter(name, section, field.name, 1.0, "", doc, kind, str,
                             choices=tuple(meta["choices"]))  # fmt: skip
    if meta.get("switch") or field.type in (bool, "bool"):
        name = meta.get("live_name", prefix + field.name)
        return LiveParameter(name, section, field.name, 1.0, "", doc, kind, bool)
    if field.type in (str, "str"):
        # text without _choice: its allowed values are checked by model.config.validate
        name = meta.get("live_name", prefix + field.name)
        return LiveParameter(name, section, field.name, 1.0, "", doc, kind, str)
    raise TypeError(
        f"config field {'.'.join(section)}.{field.name} has no _limit, _choice or _switch: "
        "a live parameter needs its type and range"
    )


def _section_fields(owner: type) -> list[dataclasses.Field]:
    return [f for f in dataclasses.fields(owner)]


def build_registry(config_type: type = GearboxConfig) -> dict[str, LiveParameter]:
    """Every live parameter of ``config_type``, in a stable order (operating
    point, faults in ``FaultConfig`` order, then the other live fields)."""
    defaults = config_type()
    params: list[LiveParameter] = []
    for f in _section_fields(type(defaults.operating)):
        params.append(_parameter(("operating",), f, "operating", ""))
    for fault_field in dataclasses.fields(type(defaults.fault)):
        owner = type(getattr(defaults.fault, fault_field.name))
        for f in _section_fields(owner):
            params.append(_parameter(("fault", fault_field.name), f, "fault",
                                     fault_prefix(owner) + "_"))  # fmt: skip
    for section in dataclasses.fields(config_type):
        value = getattr(defaults, section.name)
        if section.name in ("operating", "fault") or not dataclasses.is_dataclass(value):
            continue
        for f in _section_fields(type(value)):
            if f.metadata.get("live") or (section.name, f.name) in _LIVE_FIELDS:
                params.append(_parameter((section.name,), f, "signal", ""))
    registry: dict[str, LiveParameter] = {}
    for p in params:
        if p.name in registry:
            other = registry[p.name]
            raise TypeError(
                f"live parameter name {p.name!r} is both {other.config_path} and {p.config_path}"
            )
        registry[p.name] = p
    return registry


LIVE_PARAMETERS: dict[str, LiveParameter] = build_registry()


def parameters_of_kind(kind: str) -> list[LiveParameter]:
    return [p for p in LIVE_PARAMETERS.values() if p.kind == kind]


@functools.cache
def fault_names() -> tuple[str, ...]:
    """The faults (``FaultConfig`` fields), in order."""
    return tuple(f.name for f in dataclasses.fields(FaultConfig))


def active_faults(config: GearboxConfig) -> list[str]:
    """The faults present in ``config`` (their ``active`` property), in order."""
    return [name for name in fault_names() if getattr(config.fault, name).active]


def _get(config: Any, section: tuple[str, ...]) -> Any:
    for name in section:
        config = getattr(config, name)
    return config


def live_values(config: GearboxConfig) -> dict[str, Any]:
    """The live parameters' current values, in their own units."""
    return {
        p.name: p.from_si(getattr(_get(config, p.section), p.field))
        for p in LIVE_PARAMETERS.values()
    }


def _replace_at(obj: Any, path: tuple[str, ...], changes: dict[str, Any]) -> Any:
    if not path:
        return dataclasses.replace(obj, **changes)
    head, rest = path[0], path[1:]
    return dataclasses.replace(obj, **{head: _replace_at(getattr(obj, head), rest, changes)})


def shown(value: Any, echo: bool = True) -> str:
    """``repr(value)``, or only its type when the value came from a file we must not echo."""
    return repr(value) if echo else f"(a {type(value).__name__})"


def check_live_value(
    name: str, value: Any, config: GearboxConfig | None = None, *, echo: bool = True
) -> LiveParameter:
    """Check one value's name, type and range; return its parameter.

    Raises :class:`ConfigError` naming the parameter, the value and what is allowed.
    """
    p = LIVE_PARAMETERS.get(name)
    if p is None:
        raise ConfigError(
            f"unknown parameter {shown(name, echo)}: allowed names are "
            + ", ".join(LIVE_PARAMETERS)
        )
    p.check_type(value, shown(value, echo))
    if p.numeric:
        lim = p.limit(config)
        if not math.isfinite(value) or not lim.low <= value <= lim.high:
            raise ConfigError(f"{name} = {shown(value, echo)} is out of range: {p.allowed(config)}")
    elif p.value_type is str and value not in p.choices:
        raise ConfigError(f"{name} = {shown(value, echo)} is not allowed: {p.allowed()}")
    return p


def apply_live_values(
    config: GearboxConfig, values: Mapping[str, Any], *, echo: bool = True
) -> GearboxConfig:
    """A copy of ``config`` with the live parameters in ``values`` changed, all together.

    Raises :class:`ConfigError` naming the live parameter (its value and the
    allowed range in its unit) for an unknown name, a wrong type, a value out
    of range or an impossible combination; ``config`` is never modified.
    With ``echo=False`` the message shows no value and no unknown name, only
    their kind (for files read on behalf of a remote caller).
    """
    changes: dict[tuple[str, ...], dict[str, Any]] = {}
    # the choices first: a number's geometric range may follow one given with it
    # (spall_tooth's, the teeth of the spall_gear set together with it)
    choices = {n: v for n, v in values.items() if n in LIVE_PARAMETERS
               and not LIVE_PARAMETERS[n].numeric}  # fmt: skip
    for name, value in choices.items():
        p = check_live_value(name, value, config, echo=echo)
        changes.setdefault(p.section, {})[p.field] = p.to_si(value)
    bounds = config
    for section, fields in changes.items():
        bounds = _replace_at(bounds, section, fields)
    for name, value in values.items():
        if name in choices:
            continue
        p = check_live_value(name, value, bounds, echo=echo)
        changes.setdefault(p.section, {})[p.field] = p.to_si(value)
    candidate = config
    for section, fields in changes.items():
        candidate = _replace_at(candidate, section, fields)
    try:
        validate(candidate)
    except ConfigError as error:
        if not echo:
            # the combination's message quotes the value: name only the parameters
            raise ConfigError(
                "impossible combination of " + ", ".join(values) + " for this gearbox"
            ) from None
        raise ConfigError(_in_live_units(str(error))) from None
    return candidate


def _in_live_units(message: str) -> str:
    """Say which live parameter a config-level error is about, if it is one."""
    for p in LIVE_PARAMETERS.values():
        if message.startswith(p.config_path + " "):
            return f"{p.name} (config {p.config_path}, SI units): {message}"
    return message


def faults_differ(old: GearboxConfig, new: GearboxConfig) -> bool:
    """True when ``new`` has other fault values than ``old`` (a new fault state)."""
    return old.fault != new.fault


def parse_live_text(p: LiveParameter, text: str) -> Any:
    """One value of ``p`` from command-line text (``20``, ``outer``, ``true``)."""
    if p.value_type is bool:
        lowered = text.strip().lower()
        if lowered not in ("true", "false", "1", "0"):
            raise ValueError(f"expected true or false, got {text!r}")
        return lowered in ("true", "1")
    if p.value_type is str:
        return text.strip()
    number = float(text)
    if p.integer:
        if not number.is_integer():
            raise ValueError(f"expected an integer, got {text!r}")
        return int(number)
    return number


#: spall sizes used when only some of them are given (physics.md section 3)
PAPER_SPALL_MM = {"spall_length_mm": 2.0, "spall_width_mm": 20.0, "spall_depth_mm": 1.0}


def with_paper_spall(config: GearboxConfig, values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` completed with the paper's spall sizes when only some are given
    and ``config`` has no spall yet (the command line's and the sweep cases' rule)."""
    if any(k in values for k in PAPER_SPALL_MM) and not config.fault.spall.active:
        return {**{k: v for k, v in PAPER_SPALL_MM.items() if k not in values}, **values}
    return dict(values)


#: unit prefix of a text value in a NamedValue (its value is NaN)
TEXT_UNIT = "text: "


def si_value(config: GearboxConfig, p: LiveParameter) -> tuple[float, str]:
    """The value of ``p`` in ``config`` as a number in the config's own units, and that
    unit (a choice: its index, the unit lists the choices; text without listed
    choices: NaN, the unit is ``text: <value>``; a switch: 0 or 1)."""
    value = getattr(_get(config, p.section), p.field)
    if p.value_type is str and p.choices:
        return float(p.choices.index(value)), "one of " + ",".join(p.choices)
    if p.value_type is str:
        return math.nan, f"{TEXT_UNIT}{value}"
    if p.value_type is bool:
        return float(value), "0 or 1"
    unit = p.si_limit.unit if p.si_limit is not None else ""
    return float(value), unit or "-"
