"""A model as data: bodies, nominal phases, elements, sensors, gravity.

A :class:`ModelDescription` says what the machine is made of; it holds no
code. :mod:`.assemble` turns it into a compiled kernel (from its *topology*:
which bodies, which elements between which bodies) and a parameter vector
(from its *values*), so new values never recompile anything. The paper's
gearbox and the test rig are two descriptions built by :mod:`.drivetrain`.

Nominal phases are the angles that turn at a known speed and index the
periodic laws: a shaft's angle (stiffness table, crack breathing, whirl) and a
bearing's cage angle. Each is carried by the integrator as an exactly wrapped
angle, advancing at ``speed`` rad/s.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass

import numpy as np

from .bodies import Body, DofLayout
from .elements.base import Element
from .manufacturing import ToothErrors

#: standard gravity (m/s^2), acting along -x on every body
GRAVITY = 9.81


@dataclass(frozen=True)
class Phase:
    """A nominal angle turning at ``speed`` (rad/s, >= 0)."""

    name: str
    speed: float


@dataclass(frozen=True)
class Sensor:
    """Output channel ``channel``: the acceleration (m/s^2) of ``body.coordinate``."""

    channel: str
    body: str
    coordinate: str


@dataclass(frozen=True)
class Tacho:
    """The angle reached by a turning body: its nominal ``phase`` plus ``sense``
    times its rotation deviation; published as the once-per-revolution pulse."""

    phase: str
    body: str
    sense: float = 1.0


@dataclass(frozen=True, eq=False)
class ModelDescription:
    """Everything the integrator needs to know about a machine.

    ``tooth_errors``: the manufacturing deviations of each gear pair, in the
    order of the meshes (motor side first, the studied pair last); drawn or
    ideal, they say which gearbox this is (the mesh elements take their
    values from them).
    """

    name: str
    bodies: tuple[Body, ...]
    phases: tuple[Phase, ...]
    elements: tuple[Element, ...]
    sensors: tuple[Sensor, ...]
    tacho: Tacho
    gravity: float = GRAVITY
    tooth_errors: tuple[ToothErrors, ...] = ()
    #: names of linear spring-dampers the integrator solves exactly (Lawson's
    #: scheme, :mod:`.numerics`): each ties a pendant body (one no other element
    #: touches, a sensor resonator) to its anchor
    exact: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        layout = self.layout
        phase_names = [ph.name for ph in self.phases]
        names = [e.name for e in self.elements]
        if len(set(names)) != len(names):
            raise ValueError(f"element names must be unique, got {names}")
        for element in self.elements:
            for body in element.bodies():
                layout.body(body)
            for attr in ("phase", "cage"):
                phase = getattr(element, attr, None)
                if phase is not None and phase not in phase_names:
                    raise ValueError(f"element {element.name!r}: no phase named {phase!r}")
        for sensor in self.sensors:
            layout.index(sensor.body, sensor.coordinate)
        layout.index(self.tacho.body, "rotation")
        self.exact_blocks()  # checks what self.exact names

    def exact_blocks(self) -> list[tuple[str, str, int, int]]:
        """``(element, coordinate, anchor, pendant)`` for every coordinate of every
        element in :attr:`exact`: the pair of coordinates (layout indices) whose
        linear coupling the integrator solves exactly (:mod:`.numerics`)."""
        from .elements.spring_damper import SpringDamper

        layout = self.layout
        blocks = []
        used: set[int] = set()
        for name in self.exact:
            e = self.element(name)
            if not isinstance(e, SpringDamper) or e.b is None or e.guarded:
                raise ValueError(f"exact element {name!r} must be an unguarded spring-damper "
                                 "between two bodies")  # fmt: skip
            touching = [o.name for o in self.elements if e.a in o.bodies() and o is not e]
            if touching:
                raise ValueError(f"exact element {name!r}: its body {e.a!r} must hang on it "
                                 f"alone, but {touching} act on it too")  # fmt: skip
            for q in e.coordinates:
                pair = (layout.index(e.b, q), layout.index(e.a, q))
                if used & set(pair):
                    raise ValueError(f"exact element {name!r}: coordinate {e.b}.{q} is in "
                                     "another exact element already")  # fmt: skip
                used |= set(pair)
                blocks.append((name, q, *pair))
        return blocks

    @functools.cached_property
    def layout(self) -> DofLayout:
        return DofLayout(self.bodies)

    def phase_index(self, name: str) -> int:
        return [ph.name for ph in self.phases].index(name)

    def element(self, name: str) -> Element:
        for e in self.elements:
            if e.name == name:
                return e
        raise ValueError(f"no element named {name!r}")

    def elements_of(self, kind: type) -> list:
        return [e for e in self.elements if isinstance(e, kind)]

    def topology(self) -> dict:
        """What the compiled code depends on (names, connections, parameter names,
        ball counts) and nothing it does not (values)."""
        return {
            "bodies": [[b.name, list(b.coordinates)] for b in self.bodies],
            "phases": [ph.name for ph in self.phases],
            "elements": [
                [type(e).__name__, e.name, list(e.bodies()), list(e.parameters()),
                 getattr(e, "balls", None), getattr(e, "channels", None),
                 getattr(e, "phase", None), getattr(e, "cage", None),
                 getattr(e, "guarded", None)]
                for e in self.elements
            ],  # fmt: skip
            "sensors": [[s.channel, s.body, s.coordinate] for s in self.sensors],
            "tacho": [self.tacho.phase, self.tacho.body, self.tacho.sense],
            "exact": list(self.exact),
        }

    def topology_hash(self) -> str:
        text = json.dumps(self.topology(), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def summary(self) -> dict:
        """A plain-data view for people: bodies, elements with values, sensors."""
        return {
            "name": self.name,
            "bodies": [
                {"name": b.name, "mass": b.mass, "inertia": b.inertia} for b in self.bodies
            ],
            "phases": {ph.name: ph.speed for ph in self.phases},
            "elements": [
                {"type": type(e).__name__, "name": e.name, "bodies": list(e.bodies()),
                 **{k: float(v) for k, v in e.parameters().items()}}
                for e in self.elements
            ],  # fmt: skip
            "sensors": {s.channel: f"{s.body}.{s.coordinate}" for s in self.sensors},
            "gravity": self.gravity,
            "tooth_errors": [errors.summary() for errors in self.tooth_errors],
        }

    def inertias(self) -> np.ndarray:
        return self.layout.inertias()
