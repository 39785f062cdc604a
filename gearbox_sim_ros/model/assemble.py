"""Description -> compiled kernel (generated source) and parameter vector.

The kernel is Python source written out from the description's topology:
one ``_rhs`` with a few lines per element (each element writes its own
through :class:`_Writer`), then the net force on every coordinate, then the
fixed RK4 stepper and decimator of :data:`_STEPPER`. It goes to a cache
directory (``$GEARBOX_SIM_CACHE_DIR``, else ``$XDG_CACHE_HOME/gearbox_sim_ros``,
else ``~/.cache/gearbox_sim_ros``) as ``kernel_<hash>.py``, readable, never
into the source tree; numba compiles and caches it there.

Determinism: every law the kernel calls is ``inline="always"``, inlined by
numba into the one compiled ``advance``, so its machine code depends on its
source alone, never on what numba's cache held (a separately compiled callee
would be inlined by LLVM or not depending on the cache, and with fastmath the
rounding would follow). The file name hashes the generated text together with
the source of every law module and of this generator, so an edited law can
never meet a stale compiled kernel.

Two kernels per topology (:func:`kernel_for`): with the bearings' defect law,
and without it for runs whose bearings are all healthy (the same samples,
faster; :func:`generate_source`). Lawson's scheme (``ModelDescription.exact``,
:mod:`.numerics`) adds its lines to the stepper (:func:`_lawson_source`).

Contact events (``numerics.event_substeps``): a step in which an element's
contact opens or closes is taken again in sub-steps (see :data:`_STEPPER`);
the steps without one are the plain scheme's, bit for bit.

Parameter vector: the phase speeds, the inverse inertias in state order,
gravity, the operating point of the moment (:data:`OPERATING`: speed factor,
its rate, load factor; 1, 0, 1 in the vector, written by ``advance`` from the
profile it is given), the nominal speed of every rotation coordinate, then
each element's :meth:`parameters` in element order.

Operating profile: ``advance`` takes the speed and load as factors of the
configured operating point at every output-sample boundary, linear in between
(empty: constant). The nominal phases integrate the speed (exactly, for a
speed linear over the step), so the stiffness table, crack, whirl and cages
follow the angle actually reached; every rotation coordinate, a deviation from
its nominal angle, takes minus its nominal angular acceleration (the frame
accelerates with the set-point), which the motor's inertia torque supplies.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import re
import sys
import tempfile
from pathlib import Path
from string import Template
from types import ModuleType
from typing import Any

import numpy as np

from . import elements as _elements_pkg
from .description import ModelDescription, Sensor
from .elements import ball_bearing, base, cracked_shaft, drive, gear_mesh, spring_damper
from .elements.ball_bearing import BallBearing
from .elements.gear_mesh import GearMesh
from .numba_start import load_numba_registries

_LAW_MODULES = (base, spring_damper, ball_bearing, gear_mesh, cracked_shaft, drive)
_IMPORTS = (
    "from gearbox_sim_ros.model.elements.ball_bearing import bearing_force\n"
    "from gearbox_sim_ros.model.elements.cracked_shaft import breathing\n"
    "from gearbox_sim_ros.model.elements.drive import brake_torque\n"
    "from gearbox_sim_ros.model.elements.gear_mesh import (\n"
    "    mesh_contact_force, mesh_deflection, mesh_pairs_force,\n"
    ")\n"
    "from gearbox_sim_ros.model.elements.spring_damper import spring_damper_force\n"
)


def cache_directory() -> Path:
    """Where generated kernels (and numba's compiled copies) are kept."""
    explicit = os.environ.get("GEARBOX_SIM_CACHE_DIR")
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_CACHE_HOME")
    root = Path(xdg) if xdg else Path.home() / ".cache"
    return root / "gearbox_sim_ros"


#: the operating point of the moment, in this order after gravity: speed
#: factor (of the configured speed), its rate (1/s), load factor
OPERATING = ("speed", "speed_rate", "load")


class ParameterLayout:
    """Offset of every named parameter in the vector; see the module docstring."""

    def __init__(self, description: ModelDescription) -> None:
        d = description
        self.n_phases = len(d.phases)
        self.n_dof = d.layout.n_dof
        self.inverse_mass = self.n_phases
        self.gravity = self.n_phases + self.n_dof
        self.operating = {name: self.gravity + 1 + i for i, name in enumerate(OPERATING)}
        self.rotations = [i for i, name in enumerate(d.layout.names())
                          if name.endswith(".rotation")]  # fmt: skip
        self.nominal_speed = self.gravity + 1 + len(OPERATING)
        self.offsets: dict[tuple[str, str], int] = {}
        at = self.nominal_speed + len(self.rotations)
        for element in d.elements:
            for key in element.parameters():
                self.offsets[(element.name, key)] = at
                at += 1
        self.size = at

    def vector(self, description: ModelDescription) -> np.ndarray:
        """The parameter values of ``description`` (same topology) as the kernel reads them."""
        d = description
        p = np.empty(self.size)
        p[: self.n_phases] = [ph.speed for ph in d.phases]
        p[self.inverse_mass : self.gravity] = 1.0 / d.inertias()
        p[self.gravity] = d.gravity
        p[self.operating["speed"]] = 1.0
        p[self.operating["speed_rate"]] = 0.0
        p[self.operating["load"]] = 1.0
        # in the model's common sense of rotation (see bodies.py): sense times speed
        names = d.layout.names()
        for k, i in enumerate(self.rotations):
            body = d.layout.body(names[i].rsplit(".", 1)[0])
            p[self.nominal_speed + k] = body.speed_sense * body.speed
        for element in d.elements:
            for key, value in element.parameters().items():
                p[self.offsets[(element.name, key)]] = value
        return p


class _Writer:
    """The :class:`~.elements.base.Emitter` the elements write their lines to."""

    def __init__(
        self, description: ModelDescription, params: ParameterLayout, defect_law: bool = True
    ) -> None:
        self.defect_law = defect_law
        self.d = description
        self.params = params
        self.n = description.layout.n_dof
        self.lines: list[str] = []
        self.forces: dict[int, list[str]] = {i: [] for i in range(self.n)}
        self.channels: list[tuple[str, str]] = []
        self.mean_channels: set[str] = set()
        self.guards: list[tuple[str, str, bool]] = []
        self.watched: list[int] = []
        self.events: list[str] = []
        self.phase_values: set[int] = set()
        self.trig_phases: set[int] = set()
        self.n_tables = 0
        self.n_balls = 0
        self._element: Any = None  # the element being emitted (see start)
        self._tag = ""

    def start(self, index: int, element) -> None:
        self._element = element
        self._tag = f"e{index}"
        self.lines.append(f"# {element.name}: {type(element).__name__} {list(element.bodies())}")

    def pos(self, body: str, coordinate: str) -> str:
        return f"y[{self.d.layout.index(body, coordinate)}]"

    def vel(self, body: str, coordinate: str) -> str:
        return f"y[{self.n + self.d.layout.index(body, coordinate)}]"

    def param(self, name: str) -> str:
        return f"p[{self.params.offsets[(self._element.name, name)]}]"

    def operating(self, name: str) -> str:
        return f"p[{self.params.operating[name]}]"

    def var(self, name: str) -> str:
        return f"{self._tag}_{name}"

    def line(self, code: str) -> None:
        self.lines.append(code)

    def force(self, body: str, coordinate: str, expression: str) -> None:
        self.forces[self.d.layout.index(body, coordinate)].append(expression)

    def phase(self, name: str) -> str:
        k = self.d.phase_index(name)
        self.phase_values.add(k)
        return f"ph[{k}]"

    def cos_phase(self, name: str) -> str:
        self.trig_phases.add(self.d.phase_index(name))
        return f"trig[{2 * self.d.phase_index(name)}]"

    def sin_phase(self, name: str) -> str:
        self.trig_phases.add(self.d.phase_index(name))
        return f"trig[{2 * self.d.phase_index(name) + 1}]"

    def table(self) -> str:
        self.n_tables += 1
        return f"tables[{self.n_tables - 1}]"

    def balls(self) -> int:
        """Index of this bearing's ball offsets in the kernel's ``ball_cos`` tuple."""
        self.n_balls += 1
        return self.n_balls - 1

    def channel(self, name: str, expression: str, decimation: str = "fir") -> None:
        """An output channel; ``decimation``: ``"fir"`` (the anti-alias filter, as
        the accelerometers) or ``"mean"`` (the window mean, for signals with
        jumps that must not overshoot: see :data:`_STEPPER`)."""
        if decimation not in ("fir", "mean"):
            raise ValueError(f"channel {name!r}: decimation must be 'fir' or 'mean'")
        self.channels.append((name, expression))
        if decimation == "mean":
            self.mean_channels.add(name)

    def event(self, expression: str) -> None:
        """A small non-negative integer (an expression in this element's variables)
        that changes where the element's law is not smooth: a contact opening or
        closing. A step in which any of them changes between its stages is taken
        again in sub-steps (see :data:`_STEPPER`)."""
        self.events.append(expression)

    def guard(self, name: str, expression: str, every_sample: bool = False) -> None:
        """A displacement (m, an expression on ``y`` and ``p`` only) the divergence
        guard bounds; ``name`` is what the error message calls it. ``every_sample``:
        checked (finite and within the bound) after every output sample, else
        after every ``GUARD_PERIOD``-th and the last, with the whole state."""
        self.guards.append((f"{self._element.name} {name}", expression, every_sample))
        if every_sample:
            # its finiteness is tested on the bits of the positions it is made of:
            # a freshly computed value's bits may be folded away under fastmath
            for index in re.findall(r"y\[(\d+)\]", expression):
                if int(index) not in self.watched:
                    self.watched.append(int(index))


def _rhs_source(
    d: ModelDescription, params: ParameterLayout, explicit_only: bool = False,
    defect_law: bool = True,
) -> tuple[str, _Writer]:  # fmt: skip
    """The right-hand side's body; ``explicit_only``: without the elements solved
    exactly (Lawson's scheme: the stepper adds their part, see :data:`_STEPPER`);
    ``defect_law``: with the bearings' defect terms (:func:`generate_source`)."""
    w = _Writer(d, params, defect_law)
    skipped = set(d.exact) if explicit_only else set()
    for index, element in enumerate(d.elements):
        if element.name in skipped:
            continue
        w.start(index, element)
        element.emit(w)
    n = w.n
    body = list(w.lines)
    # the pattern of the contacts that are open or closed (see _STEPPER)
    body.append("events = 0")
    for expression in w.events:
        body.append(f"events = events * 31 + {expression}")
    body.append("# net force on every coordinate: each element with opposite signs on its bodies")
    for i in range(n):
        terms = " ".join(w.forces[i]) if w.forces[i] else "0.0"
        body.append(f"f{i} = {terms}  # {d.layout.names()[i]}")
    body.append("# accelerations: divided by the inertias, gravity along -x; a rotation,")
    body.append("# a deviation from its nominal angle, less the nominal angular acceleration")
    gravity_on = set(d.layout.translations())
    rate = f"p[{params.operating['speed_rate']}]"
    for i in range(n):
        g = f" - p[{params.gravity}]" if i in gravity_on else ""
        if i in params.rotations:
            g = f" - {rate} * p[{params.nominal_speed + params.rotations.index(i)}]"
        body.append(f"a{i} = f{i} * p[{params.inverse_mass + i}]{g}")
    body.append("for i in range(N_DOF):")
    body.append("    dydt[i] = y[N_DOF + i]")
    for i in range(n):
        body.append(f"dydt[{n + i}] = a{i}")
    if explicit_only:
        # the blocks' kinematics (dq/dt = v) is part of their L, not of the rest
        for _, _, anchor, pendant in d.exact_blocks():
            body.append(f"dydt[{anchor}] = 0.0")
            body.append(f"dydt[{pendant}] = 0.0")
    body.append("if want_raw:")
    raw = [(s.channel, _sensor_acceleration(d, s, explicit_only)) for s in d.sensors]
    raw += w.channels
    for k, (name, expression) in enumerate(raw):
        body.append(f"    raw[{k}] = {expression}  # {name}")
    if not raw:
        body.append("    pass")
    text = "\n".join("    " + line for line in body)
    w.channels = raw
    return text, w


def _sensor_acceleration(d: ModelDescription, sensor: Sensor, explicit_only: bool) -> str:
    """A sensor's acceleration; on a coordinate of an exact block in the explicit
    right-hand side, plus the block's own part, its row of ``L`` times its state."""
    i = d.layout.index(sensor.body, sensor.coordinate)
    if explicit_only:
        n = d.layout.n_dof
        for b, (_, _, anchor, pendant) in enumerate(d.exact_blocks()):
            if i in (anchor, pendant):
                row = 2 if i == anchor else 3
                cells = (anchor, pendant, n + anchor, n + pendant)
                terms = " + ".join(
                    f"exact[{b}, 0, {row}, {c}] * y[{j}]" for c, j in enumerate(cells)
                )
                return f"(a{i} + {terms})"
    return f"a{i}"


_HEADER = '''"""Kernel generated by gearbox_sim_ros.model.assemble for '$NAME' (do not edit).

State: $STATE_NAMES
Raw channels: $RAW_NAMES
"""

import math

import numba as nb
import numpy as np

$IMPORTS
N_DOF = $N_DOF
N_STATE = 2 * N_DOF
N_PHASES = $N_PHASES
#: the phases whose cos/sin the right-hand side reads (the rest only as angles)
TRIG_PHASES = $TRIG_PHASES
N_RAW = $N_RAW
$MEAN
EVENT_SUBSTEPS = $EVENT_SUBSTEPS  # sub-steps of a step in which a contact opens or closes
GUARD_PERIOD = 8  # output samples between full checks of the divergence guard
TWO_PI = 2.0 * math.pi


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _rhs(y, ph, trig, p, tables, ball_cos, ball_sin, dydt, raw, want_raw):
    """dy/dt at state y; ph: nominal phases used as values, trig: cos/sin of every phase."""
$RHS


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs(y, ph, trig, p, tables, ball_cos, ball_sin, dydt, raw):
    """The right-hand side, for use from Python."""
    _rhs(y, ph, trig, p, tables, ball_cos, ball_sin, dydt, raw, True)
'''

_STEPPER = '''

# nogil: the gearboxes of a fleet (ros/fleet.py) advance in threads, on every core
@nb.njit(cache=True, fastmath=True, error_model="numpy", nogil=True)
def advance(y, phases, p, tables, ball_cos, ball_sin, exact, dt, down, up, n_samples,
            fir, fir_centre, history, history_pos, out, states, bound, speed, load):
    """Advance n_samples output samples with classical RK4 (see model/assemble.py),
    or with Lawson's RK4 where the description solves elements exactly.

    exact: (blocks, 5, 4, 4), every exact block's L, exp(L dt / 2), exp(L dt),
    exp(L h / 2), exp(L h) for the sub-step h = dt / EVENT_SUBSTEPS on its state
    (housing, resonator: positions, then velocities; numerics.exact_propagators;
    the indices are written out below); empty for none.

    Contact events: every element may name an integer that changes where its
    law is not smooth (a tooth pair entering, leaving, losing or regaining
    contact: a corner or a jump in the force; _Writer.event), and the
    right-hand side folds them into one pattern. A step whose four stages do
    not all see the same pattern has a contact event inside it: at the first
    stage that sees another, it is thrown away and taken again as
    EVENT_SUBSTEPS sub-steps of classical (or Lawson's) RK4, whatever their own
    patterns (the first sub-step's first stage is the step's own). Across such
    an event RK4 is only first or second order (the error of a step grows with
    the corner or jump times a power of the step), and the fraction of the
    step on either side decides it: at the default step it put ~8 % error into
    a cracked gearbox's fault impulse over 1 s (README, "Contact events").

    The output rate is up/down times the integrator's (a rational resampler:
    down steps per up output samples). speed, load: factors of the configured
    speed and load at every output-sample boundary (n_samples + 1 each, linear
    over the steps in between), or both empty (constant 1).

    history: (2 L, N_RAW) double-written ring of the raw channels at the internal
    rate; history_pos: [ring position, resampling phase r in [0, up)]. Each output
    sample is the filter phase fir[r] (L taps, oldest entry first) over the
    ring's last L entries; fir_centre[r] is where in those L the filter's centre
    lies (for the mean channels). y, phases, history, history_pos are updated in
    place. states: (n_samples, N_STATE + N_PHASES) or empty.

    Returns (status, refined): refined the number of steps taken again; status
    -1, or the sample at which the divergence guard fired: a state that
    is not finite, or a guarded displacement (see guard_values) beyond bound
    (m). The transmission errors are checked after every output sample (every
    body couples into them, so a non-finite state reaches them within the
    sample), the whole state and the deflections after every GUARD_PERIOD-th and
    the last (the state handed back is always checked). It stops there; y,
    phases, history and out are then garbage and the caller restores its copy.
    """
    n_taps = fir.shape[1]
    q = p.copy()  # p with the operating point of the moment
    varying = speed.shape[0] > 0
    sample_time = 0.0
    s_start = 1.0
    s_rate = 0.0
    l_start = 1.0
    l_rate = 0.0
    s_step = 1.0
    advanced = np.zeros((3, N_PHASES))  # phase advance from t to t, t + dt/2, t + dt
    stages = np.empty((4, N_STATE))
    tmp = np.empty(N_STATE)
    trig_at = np.zeros((3, 2 * N_PHASES))  # cos/sin of the (TRIG_)phases at t, t + dt/2, t + dt
    inc_half = np.empty(2 * N_PHASES)
    inc_full = np.empty(2 * N_PHASES)
    ph = np.zeros(N_PHASES)
    sub_advanced = np.zeros((3, N_PHASES))  # as advanced and trig_at, for a sub-step
    sub_trig = np.zeros((3, 2 * N_PHASES))
    sub_inc = np.zeros((2, 2 * N_PHASES))  # cos/sin of a sub-step's half and whole turn
    pattern = 0  # the contact pattern the step's first stage sees
    refined = 0
    raw = np.empty(N_RAW + 2)
    omega = np.empty(N_PHASES)
    for k in range(N_PHASES):
        omega[k] = p[k]
    half = 0.5 * dt
    for k in range(N_PHASES):
        advanced[1, k] = omega[k] * half
        advanced[2, k] = omega[k] * dt
        inc_half[2 * k] = math.cos(omega[k] * half)
        inc_half[2 * k + 1] = math.sin(omega[k] * half)
        inc_full[2 * k] = math.cos(omega[k] * dt)
        inc_full[2 * k + 1] = math.sin(omega[k] * dt)
    pos = history_pos[0]
    phase = history_pos[1]
    record = states.shape[0] > 0
    # the guard tests the exponent bits: with fastmath the compiler may assume
    # every float is finite and fold math.isfinite (or x != x) away
    y_bits = y.view(np.int64)
    exponent = np.int64(0x7FF0000000000000)
    status = -1
    for sample in range(n_samples):
        # the steps up to this output sample: down per up samples, in whole steps
        phase += down
        n_steps = phase // up
        phase -= n_steps * up
        if varying:
            s_start = speed[sample]
            l_start = load[sample]
            if n_steps > 0:
                sample_time = n_steps * dt
                s_rate = (speed[sample + 1] - s_start) / sample_time
                l_rate = (load[sample + 1] - l_start) / sample_time
            q[$OP_RATE] = s_rate
        for step in range(n_steps):
            if varying:
                # the phases' advance under a speed linear over the step, exact
                s_step = s_start + s_rate * (step * dt)
                for k in range(N_PHASES):
                    a_half = omega[k] * (s_step * half + 0.5 * s_rate * half * half)
                    a_full = omega[k] * (s_step * dt + 0.5 * s_rate * dt * dt)
                    advanced[1, k] = a_half
                    advanced[2, k] = a_full
                    inc_half[2 * k] = math.cos(a_half)
                    inc_half[2 * k + 1] = math.sin(a_half)
                    inc_full[2 * k] = math.cos(a_full)
                    inc_full[2 * k + 1] = math.sin(a_full)
            for k in TRIG_PHASES:
                c = math.cos(phases[k])
                s = math.sin(phases[k])
                trig_at[0, 2 * k] = c
                trig_at[0, 2 * k + 1] = s
                trig_at[1, 2 * k] = c * inc_half[2 * k] - s * inc_half[2 * k + 1]
                trig_at[1, 2 * k + 1] = s * inc_half[2 * k] + c * inc_half[2 * k + 1]
                trig_at[2, 2 * k] = c * inc_full[2 * k] - s * inc_full[2 * k + 1]
                trig_at[2, 2 * k + 1] = s * inc_full[2 * k] + c * inc_full[2 * k + 1]
            # the tacho angle travels through the filter as its cosine and sine,
            # so it gets the same delay as every other channel
            reached = phases[$TACHO_PHASE] + $TACHO_SENSE * y[$TACHO_ROTATION]
            raw[N_RAW] = math.cos(reached)
            raw[N_RAW + 1] = math.sin(reached)
            # a step in which a contact of the model opens or closes (its stages
            # see different contact patterns) is taken again as EVENT_SUBSTEPS
            # sub-steps: RK4's order holds only where the forces are smooth. One
            # loop over (sub-step, stage), so the right-hand side is written once
            # (a loop per sub-step count would have the compiler copy it)
            n_sub = 1
            sub = 0
            stage = 0
            adv = advanced
            trg = trig_at
            h_sub = dt
            half_sub = half
            t_sub = 0.0
            e_half, e_full = 1, 2  # exact's propagators over h_sub / 2 and h_sub
            while True:
                if stage == 0:
                    t_sub = sub * h_sub
                    if n_sub > 1:
                        # the phases at this sub-step's start, middle and end
                        for k in range(N_PHASES):
                            for at in range(3):
                                t = t_sub + at * half_sub
                                sub_advanced[at, k] = omega[k] * (s_step * t + 0.5 * s_rate * t * t)
                        # their cos/sin turned on from the sub-step's start, as for a
                        # whole step (the turn is the same for every sub-step but
                        # under a changing speed)
                        for k in TRIG_PHASES:
                            if sub == 0:
                                c = trig_at[0, 2 * k]
                                s = trig_at[0, 2 * k + 1]
                            else:
                                c = sub_trig[2, 2 * k]
                                s = sub_trig[2, 2 * k + 1]
                            if sub == 0 or varying:
                                a_half = sub_advanced[1, k] - sub_advanced[0, k]
                                a_full = sub_advanced[2, k] - sub_advanced[0, k]
                                sub_inc[0, 2 * k] = math.cos(a_half)
                                sub_inc[0, 2 * k + 1] = math.sin(a_half)
                                sub_inc[1, 2 * k] = math.cos(a_full)
                                sub_inc[1, 2 * k + 1] = math.sin(a_full)
                            sub_trig[0, 2 * k] = c
                            sub_trig[0, 2 * k + 1] = s
                            for at in (1, 2):
                                ci = sub_inc[at - 1, 2 * k]
                                si = sub_inc[at - 1, 2 * k + 1]
                                sub_trig[at, 2 * k] = c * ci - s * si
                                sub_trig[at, 2 * k + 1] = s * ci + c * si
                        adv = sub_advanced
                        trg = sub_trig
$EXACT_START
                    for i in range(N_STATE):
                        tmp[i] = y[i]
                    at, shift = 0, t_sub
                else:
                    h = h_sub if stage == 3 else half_sub
                    previous = stages[stage - 1]
                    for i in range(N_STATE):
                        tmp[i] = y[i] + h * previous[i]
                    at, shift = (2, t_sub + h_sub) if stage == 3 else (1, t_sub + half_sub)
$EXACT_STAGE
                if varying:
                    q[$OP_SPEED] = s_step + s_rate * shift
                    q[$OP_LOAD] = l_start + l_rate * (step * dt + shift)
$PHASE_VALUES
                # the raw channels are those of the step's start: only its first
                # stage writes them. The first sub-step's first stage is the whole
                # step's, already in stages[0]
                if n_sub == 1 or sub > 0 or stage > 0:
$RHS_INLINE
                    # a stage that sees another pattern than the first ends the
                    # whole step's attempt at once
                    if stage == 0:
                        pattern = events
                    elif n_sub == 1 and EVENT_SUBSTEPS > 1 and events != pattern:
                        n_sub = EVENT_SUBSTEPS
                        h_sub = dt / n_sub
                        half_sub = 0.5 * h_sub
                        e_half, e_full = 3, 4
                        stage = 0
                        refined += 1
                        continue
                stage += 1
                if stage == 4:
                    sixth = h_sub / 6.0
                    for i in range(N_STATE):
                        slope = stages[0, i] + 2.0 * (stages[1, i] + stages[2, i]) + stages[3, i]
                        y[i] += sixth * slope
$EXACT_UPDATE
                    stage = 0
                    sub += 1
                    if sub == n_sub:
                        break
            # wrap the phases so float64 keeps its resolution over hours; the usual
            # one-turn case by subtraction, exact (Sterbenz), equal to x % TWO_PI
            for k in range(N_PHASES):
                x = phases[k] + advanced[2, k]
                if TWO_PI <= x < 2.0 * TWO_PI:
                    x -= TWO_PI
                elif not 0.0 <= x < TWO_PI:
                    x = x % TWO_PI
                phases[k] = x
            for c in range(N_RAW + 2):
                history[pos, c] = raw[c]
                history[pos + n_taps, c] = raw[c]
            pos += 1
            if pos == n_taps:
                pos = 0
        for c in range(N_RAW + 2):
            out[sample, c] = 0.0
        for k in range(n_taps):
            weight = fir[phase, k]
            for c in range(N_RAW + 2):
                out[sample, c] += weight * history[pos + k, c]
        # the mean channels: the plain mean of the 2 h + 1 raw values centred where
        # the filter is centred (same delay as every other channel), h = S // 2 for
        # S = down // up whole steps per sample (the window covers the sample's own
        # steps, one more if S is even; S = 0, upsampling: the nearest raw value);
        # non-negative weights, so no value outside the raw values' range, unlike
        # the FIR's ripple at a jump
        if N_MEAN > 0:
            offset = fir_centre[phase]
            box = (down // up) // 2
            if box > offset:
                box = offset
            if box > n_taps - 1 - offset:
                box = n_taps - 1 - offset
            centre = pos + offset
            for m in range(N_MEAN):
                c = MEAN_CHANNELS[m]
                acc = 0.0
                for k in range(centre - box, centre + box + 1):
                    acc += history[k, c]
                out[sample, c] = acc / (2 * box + 1)
        if record:
            for i in range(N_STATE):
                states[sample, i] = y[i]
            for k in range(N_PHASES):
                states[sample, N_STATE + k] = phases[k]
        # divergence guard (see the docstring)
        bad = False
$GUARD_WATCHED
        now = 0.0
$GUARD_EVERY
        if bad or now > bound:
            status = sample
            break
        if sample % GUARD_PERIOD == GUARD_PERIOD - 1 or sample == n_samples - 1:
            non_finite = 0
            for i in range(N_STATE):
                non_finite |= (y_bits[i] & exponent) == exponent
            if non_finite:
                status = sample
                break
            worst = 0.0
$GUARD_PERIODIC
            if worst > bound:
                status = sample
                break
    history_pos[0] = pos
    history_pos[1] = phase
    return status, refined


def guard_values(y, p):
    """Every displacement the guard bounds (m), by name, at state y (for messages)."""
    return [
$GUARD_NAMED
    ]
'''


def generate_source(
    description: ModelDescription, defect_law: bool = True, event_substeps: int = 3
) -> tuple[str, dict]:
    """Kernel source for ``description`` and facts about it (channels, counts).

    ``event_substeps``: the sub-steps of a step in which a contact opens or
    closes (``numerics.event_substeps``; 1: none, see :data:`_STEPPER`).

    ``defect_law=False``: the kernel for runs with every bearing healthy. Its
    bearings take the healthy law alone, as a bearing without defect terms
    does; its arguments, parameter vector and tables are the other's, and so
    are its samples, bit for bit, while no defect is active. The healthy law
    on its own runs ~1.5x faster: the defect's code, even on a branch not
    taken, slowed the whole stage loop (benchmarks/kernel_variants.py).
    """
    d = description
    params = ParameterLayout(d)
    rhs, writer = _rhs_source(d, params, defect_law=defect_law)
    phase_values = "\n".join(
        f"                ph[{k}] = phases[{k}] + adv[at, {k}]"
        for k in sorted(writer.phase_values)
    ) or "                pass"
    # the right-hand side written out in the stage loop: an inlined call binds every
    # array argument anew, and numba counts a reference on each at every exit (this
    # took the kernel from 157 to 86 ms per simulated second; benchmarks/element_kernel.py)
    inline = _rhs_source(d, params, True, defect_law)[0] if d.exact else rhs
    for pattern, repl in ((r"\by\[", "tmp["), (r"\bp\[", "q["), (r"\btrig\[", "trg[at, "),
                          (r"\bdydt\[", "stages[stage, "),
                          (r"\bwant_raw\b", "(stage == 0 and sub == 0)")):
        inline = re.sub(pattern, repl, inline)
    inline = "\n".join("                " + line for line in inline.split("\n"))
    values = dict(
        RHS_INLINE=inline,
        NAME=d.name,
        STATE_NAMES=", ".join(d.layout.names()),
        RAW_NAMES=", ".join(name for name, _ in writer.channels) + ", tacho cos, tacho sin",
        IMPORTS=_IMPORTS,
        N_DOF=d.layout.n_dof,
        N_PHASES=len(d.phases),
        # a tuple numba unrolls; one entry at least (an empty tuple has no type to loop)
        TRIG_PHASES=repr(tuple(sorted(writer.trig_phases)) or (0,)),
        N_RAW=len(writer.channels),
        RHS=rhs,
        PHASE_VALUES=phase_values,
        TACHO_PHASE=d.phase_index(d.tacho.phase),
        TACHO_SENSE=repr(float(d.tacho.sense)),
        TACHO_ROTATION=d.layout.index(d.tacho.body, "rotation"),
        OP_SPEED=params.operating["speed"],
        OP_RATE=params.operating["speed_rate"],
        OP_LOAD=params.operating["load"],
        EVENT_SUBSTEPS=event_substeps,
        **_lawson_source(d),
    )
    every = [(name, expression) for name, expression, each in writer.guards if each]
    if not every:
        raise ValueError(f"{d.name}: no element is guarded after every sample (a mesh is)")
    values["GUARD_WATCHED"] = "\n".join(
        f"        bad |= (y_bits[{i}] & exponent) == exponent" for i in writer.watched
    )
    values["GUARD_EVERY"] = "\n".join(
        f"        now = max(now, abs({expression}))  # {name}" for name, expression in every
    )
    values["GUARD_PERIODIC"] = "\n".join(
        f"            worst = max(worst, abs({expression}))  # {name}"
        for name, expression, each in writer.guards if not each
    ) or "            pass"
    values["GUARD_NAMED"] = "\n".join(
        f"        ({name!r}, {expression})," for name, expression, _ in writer.guards
    )
    mean = [k for k, (name, _) in enumerate(writer.channels) if name in writer.mean_channels]
    values["MEAN"] = f"N_MEAN = {len(mean)}\nMEAN_CHANNELS = {tuple(mean) or (0,)!r}"
    source = Template(_HEADER).substitute(values) + Template(_STEPPER).substitute(values)
    facts = {
        "raw_channels": [name for name, _ in writer.channels],
        "n_tables": writer.n_tables,
        "n_balls": writer.n_balls,
    }
    return source, facts


def _lawson_source(d: ModelDescription) -> dict[str, str]:
    """The stepper's lines of Lawson's RK4 on the exact blocks (none for plain RK4).

    Written out per block and row with the state indices as literals (a loop
    over the blocks with the indices in an array cost a third more per step
    than the arithmetic; benchmarks/schemes.py). ``E = exp(L dt / 2)`` is
    ``exact[b, 1]``, ``E^2`` is ``exact[b, 2]``. The stages (Hochbruck &
    Ostermann 2010, Acta Numerica 19, section 2.7), whose derivatives are of
    the explicit part only (the blocks' own motion is carried by ``E``)::

        Y2 = E (y + dt/2 k1)   Y3 = E y + dt/2 k2   Y4 = E^2 y + dt E k3
        y' = E^2 y + dt/6 (E^2 k1 + 2 E (k2 + k3) + k4)
    """
    blocks = d.exact_blocks()
    n = d.layout.n_dof
    values: dict[str, str] = {}
    start, stage1, stage2, stage3, update = [], [], [], [], []
    for b, (_, _, anchor, pendant) in enumerate(blocks):
        rows = (anchor, pendant, n + anchor, n + pendant)

        def times(matrix: str, r: int, vector: list[str], b: int = b) -> str:
            return " + ".join(f"exact[{b}, {matrix}, {r}, {c}] * {v}" for c, v in enumerate(vector))

        in_y = [f"y[{j}]" for j in rows]
        saved = [f"s{b}_{c}" for c in range(4)]
        k3 = [f"previous[{j}]" for j in rows]
        for r in range(4):
            start.append(f"ey{b}_{r} = {times('e_half', r, in_y)}")
            start.append(f"eey{b}_{r} = {times('e_full', r, in_y)}")
        stage1 += [f"{saved[r]} = tmp[{j}]" for r, j in enumerate(rows)]
        stage1 += [f"tmp[{j}] = {times('e_half', r, saved)}" for r, j in enumerate(rows)]
        stage2 += [f"tmp[{j}] = ey{b}_{r} + half_sub * previous[{j}]" for r, j in enumerate(rows)]
        stage3 += [f"tmp[{j}] = eey{b}_{r} + h_sub * ({times('e_half', r, k3)})"
                   for r, j in enumerate(rows)]
        for r, j in enumerate(rows):
            terms = " + ".join(
                f"exact[{b}, e_full, {r}, {c}] * stages[0, {jc}] + "
                f"2.0 * exact[{b}, e_half, {r}, {c}] * (stages[1, {jc}] + stages[2, {jc}])"
                for c, jc in enumerate(rows)
            )
            update.append(f"y[{j}] = eey{b}_{r} + sixth * ({terms} + stages[3, {j}])")
    if not blocks:
        return {**values, "EXACT_START": "", "EXACT_STAGE": "", "EXACT_UPDATE": ""}

    def indented(lines: list[str], spaces: int) -> str:
        return "\n".join(" " * spaces + line for line in lines)

    values["EXACT_START"] = indented(start, 20)
    values["EXACT_STAGE"] = "\n".join([
        " " * 20 + "if stage == 1:", indented(stage1, 24),
        " " * 20 + "elif stage == 2:", indented(stage2, 24),
        " " * 20 + "else:", indented(stage3, 24),
    ])  # fmt: skip
    values["EXACT_UPDATE"] = indented(update, 20)
    return values


def _fingerprint(source: str) -> str:
    h = hashlib.sha256(source.encode())
    for module in (*_LAW_MODULES, sys.modules[__name__], _elements_pkg):
        h.update(inspect.getsource(module).encode())
    return h.hexdigest()[:20]


class Kernel:
    """A compiled kernel for one topology, and how to feed it."""

    def __init__(
        self, description: ModelDescription, defect_law: bool = True, event_substeps: int = 3
    ) -> None:
        self.defect_law = defect_law
        self.event_substeps = event_substeps
        self.source, facts = generate_source(description, defect_law, event_substeps)
        self.raw_channels: list[str] = facts["raw_channels"]
        self.n_raw = len(self.raw_channels) + 2  # + tacho cos, sin
        self.params = ParameterLayout(description)
        self.topology = description.topology_hash()
        self.n_state = description.layout.n_state
        self.n_phases = len(description.phases)
        self.path = _write(self.source, _fingerprint(self.source))
        load_numba_registries()  # before numba's first cache load: ~0.15 s less to start
        self.module = _load(self.path)

    def parameter_vector(self, description: ModelDescription) -> np.ndarray:
        if description.topology_hash() != self.topology:
            raise ValueError("the description's topology differs from the compiled kernel's")
        return self.params.vector(description)

    @staticmethod
    def tables(description: ModelDescription) -> tuple[np.ndarray, ...]:
        tables = tuple(
            a for m in description.elements_of(GearMesh) for a in m.contact.kernel_tables()
        )  # fmt: skip
        # then the bearings' slip walks: their elements emit after the meshes
        tables += tuple(
            np.ascontiguousarray(b.slip_table, dtype=np.float64)
            for b in description.elements_of(BallBearing) if b.models_defects
        )  # fmt: skip
        return tables or (np.zeros(1),)

    @staticmethod
    def ball_trig(description: ModelDescription) -> tuple[tuple[np.ndarray, ...], ...]:
        """cos and sin of the ball offsets, one array per bearing, in element order."""
        offsets = [b.ball_offsets() for b in description.elements_of(BallBearing)]
        offsets = offsets or [np.zeros(1)]
        return tuple(np.cos(a) for a in offsets), tuple(np.sin(a) for a in offsets)

    def channel(self, name: str) -> int:
        """Column of a raw channel (sensor name or ``<mesh>.force`` ...)."""
        return self.raw_channels.index(name)


def _write(source: str, fingerprint: str) -> Path:
    directory = cache_directory()
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"kernel_{fingerprint}.py"
    if not path.exists() or path.read_text() != source:
        # atomic: concurrent processes (sweep workers) never see half a file
        fd, tmp = tempfile.mkstemp(dir=directory, suffix=".tmp")
        with os.fdopen(fd, "w") as f:
            f.write(source)
        os.replace(tmp, path)
    return path


_LOADED: dict[Path, ModuleType] = {}


def _load(path: Path) -> ModuleType:
    if path not in _LOADED:
        name = f"gearbox_sim_kernel_{path.stem}"
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        _LOADED[path] = module
    return _LOADED[path]


_KERNELS: dict[tuple[str, bool, int], Kernel] = {}


def kernel_for(
    description: ModelDescription, defect_law: bool = True, event_substeps: int = 3
) -> Kernel:
    """The compiled kernel of ``description``'s topology, with or without the
    bearings' defect law, refining contact events in ``event_substeps``
    (:func:`generate_source`; one per process, topology, law and refinement)."""
    key = (description.topology_hash(), defect_law, event_substeps)
    if key not in _KERNELS:
        _KERNELS[key] = Kernel(description, defect_law, event_substeps)
    return _KERNELS[key]


def needs_defect_law(description: ModelDescription) -> bool:
    """Whether a bearing of ``description`` has an active defect (its kernel then
    needs the defect law)."""
    return any(
        b.models_defects and b.defect.active
        for b in description.elements_of(BallBearing)
    )
