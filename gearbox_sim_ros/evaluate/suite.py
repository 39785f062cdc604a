"""Evaluation suites: fault types, severities, scenarios, seeds (no ROS).

A suite is YAML (``presets/*.yaml`` are examples)::

    name: smoke
    detection_window_s: 3.0        # a detection counts within this after the onset
    node: {noise_std: 0.2}         # node parameters of every run (config/gearbox_sim_node.yaml)
    seeds: [1]                     # every scenario runs once per seed (the node's noise seed)
    fault_types:                   # optional: more fault types, or other severity levels
      spall:
        parameter: spall_width_mm  # the live parameter that carries the severity
        fixed: {spall_length_mm: 2.0, spall_depth_mm: 1.0}   # set with it at the onset
        levels: {mild: 5.0, moderate: 10.0, severe: 40.0}    # severity -> parameter value
    scenarios:
      - name: healthy              # no fault: false alarms only
        duration_s: 20.0
      - name: spall
        fault: spall
        severities: [severe]       # level names or parameter values
        run_in_s: 8.0              # healthy time before the onset
        after_s: 4.0               # time after the onset
        grow_s: 0.0                # > 0: the severity parameter ramps up from 0 over this
        profile: []                # optional speed/load changes, in the scenario format

Each (scenario, severity, seed) becomes one :class:`RunSpec`: the node's
parameters and a scenario in the format of :mod:`gearbox_sim_ros.scenario`,
which the node loads at start (``scenario_file``), so the faults go through
the package's own scenario machinery. The onset must lie on the chunk grid;
the node applies changes at chunk boundaries.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from ..model.config import ConfigError, load_config
from ..scenario import LIVE_PARAMETERS, apply_live_values, parse_scenario

PRESETS = ("smoke", "cm-benchmark")


@dataclass(frozen=True)
class FaultType:
    """A fault the node can inject, graded by one live parameter."""

    name: str
    parameter: str
    levels: dict[str, float]
    fixed: dict[str, float] = field(default_factory=dict)

    def values(self, severity_value: float) -> dict[str, float]:
        return {**self.fixed, self.parameter: float(severity_value)}


#: the faults the model has; a suite may add more under ``fault_types``
BUILTIN_FAULT_TYPES: dict[str, FaultType] = {
    "spall": FaultType(
        "spall", "spall_width_mm",
        {"mild": 5.0, "moderate": 10.0, "severe": 40.0},
        {"spall_length_mm": 2.0, "spall_depth_mm": 1.0},
    ),
    "crack": FaultType(
        "crack", "crack_angle_deg", {"mild": 20.0, "moderate": 45.0, "severe": 60.0}
    ),
}  # fmt: skip


@dataclass(frozen=True)
class RunSpec:
    """One run: a scenario at one severity and seed."""

    run_id: str
    scenario: str
    fault_type: str | None
    severity: str | None
    severity_value: float | None
    seed: int
    onset_s: float | None
    duration_s: float
    node_parameters: dict[str, Any]
    events: list[dict[str, Any]]

    def scenario_yaml(self) -> str:
        return yaml.safe_dump(self.events, sort_keys=False)


@dataclass(frozen=True)
class Suite:
    name: str
    detection_window_s: float
    chunk_duration_s: float
    runs: tuple[RunSpec, ...]
    source: dict[str, Any]
    fault_types: dict[str, FaultType]

    @property
    def simulated_s(self) -> float:
        return sum(r.duration_s for r in self.runs)


def _number(raw: Any, where: str, low: float = 0.0, strict: bool = False) -> float:
    ok = isinstance(raw, int | float) and not isinstance(raw, bool) and math.isfinite(raw)
    if not ok or raw < low or (strict and raw == low):
        sign = ">" if strict else ">="
        raise ConfigError(f"{where} = {raw!r} must be a number {sign} {low:g}")
    return float(raw)


def _fault_types(raw: Any) -> dict[str, FaultType]:
    types = dict(BUILTIN_FAULT_TYPES)
    if raw is None:
        return types
    if not isinstance(raw, Mapping):
        raise ConfigError("fault_types must be a mapping of name: {parameter, levels, fixed}")
    for name, spec in raw.items():
        where = f"fault_types.{name}"
        if not isinstance(spec, Mapping):
            raise ConfigError(f"{where} must be a mapping with parameter, levels (and fixed)")
        parameter = spec.get("parameter", types[name].parameter if name in types else None)
        if parameter not in LIVE_PARAMETERS:
            raise ConfigError(
                f"{where}.parameter = {parameter!r}: allowed live parameters are "
                + ", ".join(LIVE_PARAMETERS)
            )
        levels = spec.get("levels", types[name].levels if name in types else None)
        if not isinstance(levels, Mapping) or not levels:
            raise ConfigError(f"{where}.levels must be a non-empty mapping of name: value")
        fixed = spec.get("fixed", types[name].fixed if name in types else {})
        for key in fixed:
            if key not in LIVE_PARAMETERS:
                raise ConfigError(f"{where}.fixed: unknown live parameter {key!r}")
        types[name] = FaultType(
            str(name), parameter,
            {str(k): _number(v, f"{where}.levels.{k}") for k, v in levels.items()},
            {str(k): float(v) for k, v in fixed.items()},
        )  # fmt: skip
    return types


def _on_grid(t: float, chunk: float, where: str) -> float:
    k = round(t / chunk)
    if abs(k * chunk - t) > 1e-9:
        raise ConfigError(
            f"{where} = {t:g} s is not on the chunk grid: must be a multiple of "
            f"chunk_duration {chunk:g} s (changes apply at chunk boundaries)"
        )
    return round(k * chunk, 9)


def parse_suite(data: Any, name: str | None = None) -> Suite:
    """Build a suite from parsed YAML; raises :class:`ConfigError` naming the field."""
    if not isinstance(data, Mapping):
        raise ConfigError("a suite must be a mapping with name, scenarios, ...")
    source = copy.deepcopy(dict(data))
    suite_name = str(data.get("name") or name or "suite")
    window = _number(data.get("detection_window_s", 3.0), "detection_window_s", strict=True)
    node = dict(data.get("node") or {})
    for forbidden in ("seed", "scenario_file", "rate_factor", "use_sim_time"):
        if forbidden in node:
            raise ConfigError(
                f"node.{forbidden} is set by the harness (seeds: 'seeds'; speed: --speed)"
            )
    chunk = _number(node.get("chunk_duration", 0.1), "node.chunk_duration", strict=True)
    seeds = data.get("seeds", [0])
    fault_types = _fault_types(data.get("fault_types"))
    base = load_config(node.get("config_file") or None)
    live = {k: v for k, v in node.items() if k in LIVE_PARAMETERS}
    try:
        base = apply_live_values(base, live)
    except ConfigError as error:
        raise ConfigError(f"node: {error}") from None
    scenarios = data.get("scenarios")
    if not isinstance(scenarios, list) or not scenarios:
        raise ConfigError("scenarios must be a non-empty list")
    runs: list[RunSpec] = []
    seen: set[str] = set()
    for i, raw in enumerate(scenarios):
        where = f"scenarios[{i}]"
        if not isinstance(raw, Mapping) or not raw.get("name"):
            raise ConfigError(f"{where} must be a mapping with a name")
        sname = str(raw["name"])
        where = f"scenario {sname!r}"
        run_seeds = raw.get("seeds", seeds)
        if not isinstance(run_seeds, list) or not run_seeds or not all(
            isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**31 for s in run_seeds
        ):
            raise ConfigError(f"{where}: seeds = {run_seeds!r} must be a list of integers >= 0")
        profile = list(raw.get("profile") or [])
        fault = raw.get("fault")
        if fault is None:
            duration = _on_grid(_number(raw.get("duration_s"), f"{where} duration_s", strict=True),
                                chunk, f"{where} duration_s")  # fmt: skip
            cases = [(None, None, None, None, duration, profile)]
        else:
            if fault not in fault_types:
                raise ConfigError(
                    f"{where}: fault = {fault!r}: allowed {', '.join(sorted(fault_types))}"
                )
            ftype = fault_types[fault]
            run_in = _on_grid(_number(raw.get("run_in_s"), f"{where} run_in_s", strict=True),
                              chunk, f"{where} run_in_s")  # fmt: skip
            after = _on_grid(_number(raw.get("after_s"), f"{where} after_s", strict=True),
                             chunk, f"{where} after_s")  # fmt: skip
            grow = _number(raw.get("grow_s", 0.0), f"{where} grow_s")
            severities = raw.get("severities", list(ftype.levels))
            if not isinstance(severities, list) or not severities:
                raise ConfigError(f"{where}: severities must be a non-empty list")
            cases = []
            for sev in severities:
                if isinstance(sev, str):
                    if sev not in ftype.levels:
                        raise ConfigError(
                            f"{where}: severity {sev!r}: allowed {', '.join(ftype.levels)} "
                            "or a value of " + ftype.parameter
                        )
                    label, value = sev, ftype.levels[sev]
                else:
                    value = _number(sev, f"{where} severity", strict=True)
                    label = f"{ftype.parameter}={value:g}"
                events = list(profile)
                onset_values = ftype.values(value)
                if grow > 0:
                    onset_values = {**onset_values, ftype.parameter: 0.0}
                events.append(
                    {"at": run_in, "set": onset_values, "label": f"onset {fault} {label}"}
                )
                if grow > 0:
                    events.append({"from": run_in, "to": run_in + grow,
                                   "ramp": {ftype.parameter: [0.0, value]}})  # fmt: skip
                cases.append((fault, label, value, run_in, run_in + after, events))
        for fault_name, label, value, onset, duration, events in cases:
            try:
                parse_scenario(events, base)
            except ConfigError as error:
                raise ConfigError(f"{where}: {error}") from None
            for seed in run_seeds:
                run_id = "-".join(
                    str(p).replace("=", "").replace(" ", "") for p in (sname, label) if p
                ) + f"-s{seed}"
                if run_id in seen:
                    raise ConfigError(f"{where}: run {run_id!r} appears twice")
                seen.add(run_id)
                params = {**node, "seed": int(seed)}
                runs.append(RunSpec(
                    run_id, sname, fault_name, label, value, int(seed), onset, duration,
                    params, copy.deepcopy(events),
                ))  # fmt: skip
    return Suite(suite_name, window, chunk, tuple(runs), source, fault_types)


def load_suite(path: str | Path | None = None, preset: str | None = None) -> Suite:
    """A suite from a YAML file or by preset name (``smoke``, ``cm-benchmark``)."""
    if (path is None) == (preset is None):
        raise ConfigError("give a suite file or a preset, not both or neither")
    if preset is not None:
        if preset not in PRESETS:
            raise ConfigError(f"--preset = {preset!r}: allowed {', '.join(PRESETS)}")
        text = resources.files(__package__).joinpath(f"presets/{preset}.yaml").read_text()
        name = preset
    else:
        try:
            text = Path(path).read_text()
        except OSError as error:
            raise ConfigError(f"--suite = {str(path)!r} cannot be read: {error}") from None
        name = Path(path).stem
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ConfigError(f"suite {name!r} is not valid YAML: {error}") from None
    return parse_suite(data, name)
