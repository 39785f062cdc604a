"""Deep-groove ball bearing: Hertzian balls with radial clearance and a turning cage.

Between the inner race (on the shaft) and the outer race (in the housing),
physics.md section 5::

    phi_i   = phi_cage + 2 pi i / N_b                  i = 0 .. N_b - 1
    delta_i = (x_in - x_out) cos(phi_i) + (y_in - y_out) sin(phi_i) - c_r
    F_i     = max(0, K_b delta_i^1.5 + c_b d(delta_i)/dt)   if delta_i > 0, else 0

and each ball pushes the outer race along ``(cos phi_i, sin phi_i)``, the
inner race the opposite way. The cage angle is a nominal phase turning at
``omega_shaft (1 - (d/D) cos(contact angle)) / 2``; the rate of ``delta_i`` is
taken at a fixed cage angle.

Local defects (Sawalhi & Randall 2008, MSSP 22, parts 1 and 2; physics.md
section 10). A defect of width ``w`` (arc length along the rolling direction)
and depth ``h`` takes away part of the approach of a ball over it: a ball of
radius ``r_b`` whose contact lies ``u`` inside the nearer edge of the defect
rests on that edge, so it drops by::

    drop(u) = min(h, r_b - sqrt(r_b^2 - min(u, r_b)^2)),   0 <= u <= w/2

smoothly from 0 at the edge (entry and exit follow the ball's geometry) to at
most ``min(h, r_b - sqrt(r_b^2 - (w/2)^2))`` in the middle, and the ball's
law uses ``c_r + drop`` for its clearance. Where the defect is, by kind:

- ``outer``: fixed in the housing at ``defect_angle`` (rad, in the model's
  x-y frame); ball ``i`` is over it at the arc ``R_o wrap(phi_i - angle)``
  on the outer raceway (radius ``R_o = (D + d)/2``);
- ``inner``: on the inner race, turning with the shaft's phase: the arc is
  ``R_i wrap(phi_i - angle - phi_shaft)`` (``R_i = (D - d)/2``);
- ``ball``: on ball 0, at ``angle`` from the outward direction at spin phase
  0, turning with the ball's spin (its own phase, at BSF relative to the
  cage); it meets the outer race where ``spin + angle = 0`` and the inner race
  half a spin later, at the arcs ``r_b wrap(spin + angle)`` and
  ``r_b wrap(spin + angle - pi)``, so twice per spin (2 BSF).

The drop's own rate is not added to the contact's rate (the rate is taken at
a fixed cage angle, as for the healthy bearing).

Cage slip (Randall & Antoni 2011: 1-2 %): the balls run at the cage angle plus
``slip * s(t)``, where ``s`` is a seeded random walk (:func:`slip_walk`),
tabulated per ball spacing over ``SLIP_TABLE_TURNS`` cage turns and read at
its own phase (one turn per ``SLIP_TABLE_TURNS`` cage turns): the cage's
speed, averaged over each ball spacing, deviates from nominal by a random
fraction with standard deviation ``slip``, so the intervals between ball
passes vary by ``slip`` and the lines of the envelope spectrum smear, more at
higher harmonics. Slip only matters to a defect, and is applied only while one
is active, so a healthy bearing stays exactly the healthy law.

Every defect value (kind, size, angle, slip) is a parameter of the kernel's
vector, the slip walk one of its tables: changing the defect between chunks
never recompiles.

>>> round(float(ball_contact_force(10e-6 + 4e-6, 0.0, 9.25e9, 200.0, 10e-6)), 3)
74.0
>>> round(float(defect_drop(0.0, 1e-3, 1e-3, 3.97e-3)) * 1e6, 2)  # in the middle, um
31.61
>>> float(defect_drop(0.5e-3, 1e-3, 1e-3, 3.97e-3))  # at the edge
0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba as nb
import numpy as np

from ..bodies import DofLayout
from .base import LAW_OPTIONS, Emitter

TWO_PI = 2.0 * math.pi
#: cage turns over which the slip walk repeats (its table has balls x this entries)
SLIP_TABLE_TURNS = 64
#: the defect kinds, and their codes in the parameter vector
DEFECT_KINDS = ("none", "outer", "inner", "ball")


@nb.njit(**LAW_OPTIONS)
def ball_contact_force(
    approach: float, rate: float, stiffness: float, damping: float, clearance: float
) -> float:
    """Load of one ball (N, >= 0) for the races' approach along its direction (m)."""
    delta = max(approach - clearance, 0.0)
    touching = 1.0 if delta > 0.0 else 0.0
    return max(stiffness * delta * math.sqrt(delta) + touching * damping * rate, 0.0)


@nb.njit(**LAW_OPTIONS)
def wrap_angle(angle: float) -> float:
    """``angle`` (rad) wrapped to [-pi, pi)."""
    return angle - TWO_PI * math.floor(angle * (1.0 / TWO_PI) + 0.5)


@nb.njit(**LAW_OPTIONS)
def defect_drop(arc: float, width: float, depth: float, ball_radius: float) -> float:
    """How far (m, >= 0) a ball drops into a defect whose centre is ``arc`` (m) away
    along the rolling direction; see the module docstring."""
    inside = min(max(0.5 * width - abs(arc), 0.0), ball_radius)
    return min(depth, ball_radius - math.sqrt(ball_radius * ball_radius - inside * inside))


@nb.njit(**LAW_OPTIONS)
def slip_offset(table: np.ndarray, slip_phase: float, slip: float) -> float:
    """The balls' angle ahead of the nominal cage (rad): the periodic walk ``table``,
    linearly interpolated at ``slip_phase``, times ``slip``."""
    n = table.shape[0]
    turns = slip_phase * (1.0 / TWO_PI)
    at = (turns - math.floor(turns)) * n
    i = min(int(at), n - 1)
    j = i + 1 if i + 1 < n else 0
    return slip * (table[i] + (at - i) * (table[j] - table[i]))


@nb.njit(**LAW_OPTIONS)
def defect_positions(
    balls_at: float, shaft_phase: float, spin_phase: float, ball: float, width: float,
    depth: float, angle: float, ball_radius: float,
) -> tuple[float, float, float]:  # fmt: skip
    """Where the race defects are seen from ball 0 at ``balls_at`` (rad: outer, inner),
    and how far ball 0 drops into its own defect (m, ``ball`` 1.0 for a ball defect)."""
    outer_at = wrap_angle(angle - balls_at)
    inner_at = wrap_angle(angle + shaft_phase - balls_at)
    spin = spin_phase + angle
    ball_drop = ball * (
        defect_drop(ball_radius * wrap_angle(spin), width, depth, ball_radius)
        + defect_drop(ball_radius * wrap_angle(spin - math.pi), width, depth, ball_radius)
    )  # fmt: skip
    return outer_at, inner_at, ball_drop


@nb.njit(**LAW_OPTIONS)
def race_drop(
    at: float, outer_at: float, inner_at: float, outer: float, inner: float, width: float,
    depth: float, ball_radius: float, outer_radius: float, inner_radius: float,
) -> float:  # fmt: skip
    """How far a ball ``at`` (rad) from ball 0 drops into a race defect (m)."""
    drop = outer * defect_drop(outer_radius * wrap_angle(at - outer_at), width, depth,
                               ball_radius)  # fmt: skip
    return drop + inner * defect_drop(inner_radius * wrap_angle(at - inner_at), width, depth,
                                      ball_radius)  # fmt: skip


@nb.njit(**LAW_OPTIONS)
def bearing_force(
    dx: float, dy: float, dvx: float, dvy: float, cos_cage: float, sin_cage: float,
    ball_cos: np.ndarray, ball_sin: np.ndarray, stiffness: float, damping: float,
    clearance: float, cage_phase: float, shaft_phase: float, spin_phase: float,
    slip_phase: float, slip_table: np.ndarray, outer: float, inner: float, ball: float,
    width: float, depth: float, angle: float, slip: float, ball_radius: float,
    outer_radius: float, inner_radius: float,
) -> tuple[float, float]:  # fmt: skip
    """Sum of the ball loads on the outer race (x, y), N; the inner race takes minus it.

    ``ball_cos``, ``ball_sin``: cos and sin of each ball's offset ``2 pi i / N_b``
    from the cage angle. ``outer``, ``inner``, ``ball``: 1.0 for the defect's
    kind, else 0.0; ``depth`` 0 is no defect (then the phases, the slip and the
    rest are not used). See the module docstring.
    """
    outer_at = 0.0
    inner_at = 0.0
    ball_drop = 0.0
    if depth > 0.0:
        # the balls run ahead of the nominal cage by the slip
        offset = slip_offset(slip_table, slip_phase, slip)
        c_off = math.cos(offset)
        s_off = math.sin(offset)
        c = cos_cage * c_off - sin_cage * s_off
        sin_cage = sin_cage * c_off + cos_cage * s_off
        cos_cage = c
        outer_at, inner_at, ball_drop = defect_positions(
            cage_phase + offset, shaft_phase, spin_phase, ball, width, depth, angle, ball_radius
        )
    # in the cage's frame the ball directions are the fixed offsets: turn the
    # relative motion into it once, not every ball's direction out of it
    ax = dx * cos_cage + dy * sin_cage
    ay = dy * cos_cage - dx * sin_cage
    vx = dvx * cos_cage + dvy * sin_cage
    vy = dvy * cos_cage - dvx * sin_cage
    fx = 0.0
    fy = 0.0
    n_balls = ball_cos.shape[0]
    if depth > 0.0:
        spacing = TWO_PI / n_balls
        for i in range(n_balls):
            c = ball_cos[i]
            s = ball_sin[i]
            drop = race_drop(i * spacing, outer_at, inner_at, outer, inner, width, depth,
                             ball_radius, outer_radius, inner_radius)  # fmt: skip
            if i == 0:
                drop += ball_drop
            force = ball_contact_force(ax * c + ay * s, vx * c + vy * s, stiffness, damping,
                                       clearance + drop)  # fmt: skip
            fx += force * c
            fy += force * s
    else:
        # branch-free so the loop over balls vectorises: a ball off its race gives 0.
        # The trip count comes from the array at run time: one known at compile time
        # (or read from the parameters) made this ~15 % slower (unrolled, not vectorised)
        for i in range(n_balls):
            c = ball_cos[i]
            s = ball_sin[i]
            force = ball_contact_force(ax * c + ay * s, vx * c + vy * s, stiffness, damping,
                                       clearance)  # fmt: skip
            fx += force * c
            fy += force * s
    # and the sum back out of the cage's frame
    return fx * cos_cage - fy * sin_cage, fx * sin_cage + fy * cos_cage


def slip_walk(balls: int, rng: np.random.Generator, turns: int = SLIP_TABLE_TURNS) -> np.ndarray:
    """A periodic random walk of the balls' angle (rad) for a unit slip: one entry per
    ball spacing over ``turns`` cage turns.

    Each step is a normal draw of one ball spacing ``2 pi / balls`` in standard
    deviation, i.e. the cage's speed over that spacing is off its nominal by a
    fraction of standard deviation 1 (scaled by the slip at run time); the
    walk's drift is taken out so it closes on itself (a Brownian bridge) and
    its table is periodic.
    """
    n = balls * turns
    steps = rng.standard_normal(n) * (TWO_PI / balls)
    steps -= steps.mean()
    walk = np.concatenate(([0.0], np.cumsum(steps[:-1])))
    return np.ascontiguousarray(walk - walk.mean())


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def ball_loads_of(
    relative: np.ndarray, cage_angle: np.ndarray, balls: int,
    stiffness: float, damping: float, clearance: float,
    defect_phases: np.ndarray, slip_table: np.ndarray, defect: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Load of every ball (N), ``(n, balls)``, for rows ``relative = (dx, dy, dvx, dvy)``
    of inner minus outer race, by the same law as the integrator.

    ``defect_phases``: rows (shaft, spin, slip phase), ``defect``: the defect's
    parameters in the order of :meth:`BallBearing.parameters` (``outer`` ..
    ``inner_radius``); its depth 0 is the healthy law (the phases unused).
    """
    n = relative.shape[0]
    loads = np.empty((n, balls))
    outer, inner, ball, width, depth, angle, slip = defect[0], defect[1], defect[2], \
        defect[3], defect[4], defect[5], defect[6]  # fmt: skip
    ball_radius, outer_radius, inner_radius = defect[7], defect[8], defect[9]
    for row in range(n):
        cage = cage_angle[row]
        outer_at, inner_at, ball_drop = 0.0, 0.0, 0.0
        if depth > 0.0:
            cage += slip_offset(slip_table, defect_phases[row, 2], slip)
            outer_at, inner_at, ball_drop = defect_positions(
                cage, defect_phases[row, 0], defect_phases[row, 1], ball, width, depth, angle,
                ball_radius,
            )  # fmt: skip
        cos_cage = math.cos(cage)
        sin_cage = math.sin(cage)
        dx, dy, dvx, dvy = relative[row, 0], relative[row, 1], relative[row, 2], relative[row, 3]
        for i in range(balls):
            offset = 2.0 * math.pi * i / balls
            c = cos_cage * math.cos(offset) - sin_cage * math.sin(offset)
            s = sin_cage * math.cos(offset) + cos_cage * math.sin(offset)
            drop = 0.0
            if depth > 0.0:
                drop = race_drop(offset, outer_at, inner_at, outer, inner, width, depth,
                                 ball_radius, outer_radius, inner_radius)  # fmt: skip
                if i == 0:
                    drop += ball_drop
            loads[row, i] = ball_contact_force(dx * c + dy * s, dvx * c + dvy * s, stiffness,
                                               damping, clearance + drop)  # fmt: skip
    return loads


def cage_ratio(ball_diameter: float, pitch_diameter: float, contact_angle_deg: float) -> float:
    """Cage speed over shaft speed, outer race fixed: ``(1 - (d/D) cos(contact angle)) / 2``."""
    return 0.5 * (1.0 - ball_diameter / pitch_diameter * math.cos(math.radians(contact_angle_deg)))


@dataclass(frozen=True)
class BearingDefectGeometry:
    """A local defect on one bearing, as the law takes it (see the module docstring):
    ``kind`` one of :data:`DEFECT_KINDS`, ``width`` and ``depth`` (m), ``angle``
    (rad, where it is: in the housing, on the inner race at shaft phase 0, or
    on ball 0 at spin phase 0), ``slip`` (fraction of the cage speed)."""

    kind: str = "none"
    width: float = 0.0
    depth: float = 0.0
    angle: float = 0.0
    slip: float = 0.0

    @property
    def active(self) -> bool:
        return self.kind != "none" and self.width > 0.0 and self.depth > 0.0


@dataclass(frozen=True)
class BallBearing:
    """``balls`` Hertzian contacts of stiffness ``stiffness`` (N/m^1.5), contact
    ``damping`` (N s/m), radial ``clearance`` (m), between ``inner`` and ``outer``;
    ``cage`` names the nominal phase of the cage.

    For local defects: ``shaft_phase``, ``spin_phase`` and ``slip_phase`` name
    the phases of the inner race (the shaft), of the balls' spin relative to the
    cage and of the slip walk ``slip_table``; ``ball_diameter`` and
    ``pitch_diameter`` (m) give the ball and raceway radii; ``defect`` is the
    defect in effect (none by default)."""

    name: str
    inner: str
    outer: str
    cage: str
    balls: int
    stiffness: float
    damping: float
    clearance: float
    #: radial load (N) the linearisation assumes: an upper bound of what it carries
    radial_load_bound: float = 0.0
    shaft_phase: str = ""
    spin_phase: str = ""
    slip_phase: str = ""
    ball_diameter: float = 0.0
    pitch_diameter: float = 0.0
    defect: BearingDefectGeometry = BearingDefectGeometry()
    slip_table: np.ndarray = field(default_factory=lambda: np.zeros(1), compare=False,
                                   repr=False)  # fmt: skip

    @property
    def models_defects(self) -> bool:
        """Whether the kernel's law carries the defect terms (the phases are named)."""
        return bool(self.shaft_phase and self.spin_phase and self.slip_phase)

    def bodies(self) -> tuple[str, ...]:
        return (self.inner, self.outer)

    def parameters(self) -> dict[str, float]:
        values = {"stiffness": self.stiffness, "damping": self.damping,
                  "clearance": self.clearance}  # fmt: skip
        if self.models_defects:
            d = self.defect
            on = d.active
            values.update(
                defect_outer=float(on and d.kind == "outer"),
                defect_inner=float(on and d.kind == "inner"),
                defect_ball=float(on and d.kind == "ball"),
                defect_width=d.width if on else 0.0,
                defect_depth=d.depth if on else 0.0,
                defect_angle=d.angle if on else 0.0,
                slip=d.slip if on else 0.0,
                ball_radius=0.5 * self.ball_diameter,
                outer_radius=0.5 * (self.pitch_diameter + self.ball_diameter),
                inner_radius=0.5 * (self.pitch_diameter - self.ball_diameter),
            )
        return values

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """``(u, k, c)`` per axis, at its stiffest under ``radial_load_bound``.

        Hertz ``F = K delta^1.5`` has the slope ``1.5 K^(2/3) F^(1/3)``; taken for
        every ball at the Stribeck maximum ball load ``5 F_r / Z``, with
        ``sum cos^2 = Z / 2`` per axis (an upper bound of the bearing's stiffness).
        """
        ball_load = 5.0 * self.radial_load_bound / self.balls
        k_ball = 1.5 * self.stiffness ** (2.0 / 3.0) * ball_load ** (1.0 / 3.0)
        terms = []
        for q in ("x", "y"):
            u = np.zeros(layout.n_dof)
            u[layout.index(self.inner, q)] = 1.0
            u[layout.index(self.outer, q)] = -1.0
            terms.append((u, 0.5 * self.balls * k_ball, 0.5 * self.balls * self.damping))
        return terms

    def ball_offsets(self) -> np.ndarray:
        return 2.0 * np.pi * np.arange(self.balls) / self.balls

    def emit(self, out: Emitter) -> None:
        k = out.balls()
        fx, fy = out.var("x"), out.var("y")
        i, o = self.inner, self.outer
        out.line(
            f"{fx}, {fy} = bearing_force("
            f"{out.pos(i, 'x')} - {out.pos(o, 'x')}, {out.pos(i, 'y')} - {out.pos(o, 'y')}, "
            f"{out.vel(i, 'x')} - {out.vel(o, 'x')}, {out.vel(i, 'y')} - {out.vel(o, 'y')}, "
            f"{out.cos_phase(self.cage)}, {out.sin_phase(self.cage)}, ball_cos[{k}], "
            f"ball_sin[{k}], {out.param('stiffness')}, {out.param('damping')}, "
            f"{out.param('clearance')}, {self._defect_arguments(out)})"
        )
        out.force(i, "x", f"-{fx}")
        out.force(i, "y", f"-{fy}")
        out.force(o, "x", f"+{fx}")
        out.force(o, "y", f"+{fy}")
        for q in ("x", "y"):
            out.guard(f"deflection {q}", f"{out.pos(i, q)} - {out.pos(o, q)}")

    def _defect_arguments(self, out: Emitter) -> str:
        if not (self.models_defects and out.defect_law):
            # no defect terms: depth 0 keeps the law on its healthy branch, and the
            # compiler drops the other (the kernel without the defect law, assemble.py)
            return "0.0, 0.0, 0.0, 0.0, ball_cos[0], " + ", ".join(["0.0"] * 7 + ["1.0"] * 3)
        names = ("defect_outer", "defect_inner", "defect_ball", "defect_width", "defect_depth",
                 "defect_angle", "slip", "ball_radius", "outer_radius", "inner_radius")  # fmt: skip
        return ", ".join(
            [out.phase(self.cage), out.phase(self.shaft_phase), out.phase(self.spin_phase),
             out.phase(self.slip_phase), out.table()] + [out.param(n) for n in names]
        )  # fmt: skip

    def loads(self, relative: np.ndarray, cage_angle: np.ndarray, include_damping: bool = True,
              defect_phases: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
        """Load of every ball (N), ``(n, balls)``; see :func:`ball_loads_of`.

        ``defect_phases``: ``(n, 3)`` shaft, spin and slip phases (rad) of the
        rows, needed when the bearing has an active defect.
        """
        relative = np.ascontiguousarray(relative, dtype=np.float64)
        values = self.parameters()
        names = ("defect_outer", "defect_inner", "defect_ball", "defect_width", "defect_depth",
                 "defect_angle", "slip", "ball_radius", "outer_radius", "inner_radius")  # fmt: skip
        defect = np.array([values.get(name, 0.0) for name in names])
        if defect[4] > 0.0 and defect_phases is None:
            raise ValueError(f"{self.name} has a defect: its loads need the defect phases")
        phases = (np.zeros((relative.shape[0], 3)) if defect_phases is None
                  else np.ascontiguousarray(defect_phases, dtype=np.float64))  # fmt: skip
        return ball_loads_of(
            relative, np.ascontiguousarray(cage_angle, dtype=np.float64), self.balls,
            self.stiffness, self.damping if include_damping else 0.0, self.clearance,
            phases, np.ascontiguousarray(self.slip_table, dtype=np.float64), defect,
        )  # fmt: skip
