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

>>> round(float(ball_contact_force(10e-6 + 4e-6, 0.0, 9.25e9, 200.0, 10e-6)), 3)
74.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..bodies import DofLayout
from .base import LAW_OPTIONS, Emitter


@nb.njit(**LAW_OPTIONS)
def ball_contact_force(
    approach: float, rate: float, stiffness: float, damping: float, clearance: float
) -> float:
    """Load of one ball (N, >= 0) for the races' approach along its direction (m)."""
    delta = max(approach - clearance, 0.0)
    touching = 1.0 if delta > 0.0 else 0.0
    return max(stiffness * delta * math.sqrt(delta) + touching * damping * rate, 0.0)


@nb.njit(**LAW_OPTIONS)
def bearing_force(
    dx: float, dy: float, dvx: float, dvy: float, cos_cage: float, sin_cage: float,
    ball_cos: np.ndarray, ball_sin: np.ndarray, stiffness: float, damping: float,
    clearance: float,
) -> tuple[float, float]:  # fmt: skip
    """Sum of the ball loads on the outer race (x, y), N; the inner race takes minus it.

    ``ball_cos``, ``ball_sin``: cos and sin of each ball's offset ``2 pi i / N_b``
    from the cage angle.
    """
    # in the cage's frame the ball directions are the fixed offsets: turn the
    # relative motion into it once, not every ball's direction out of it
    ax = dx * cos_cage + dy * sin_cage
    ay = dy * cos_cage - dx * sin_cage
    vx = dvx * cos_cage + dvy * sin_cage
    vy = dvy * cos_cage - dvx * sin_cage
    fx = 0.0
    fy = 0.0
    # branch-free so the loop over balls vectorises: a ball off its race gives 0.
    # The trip count comes from the array at run time: one known at compile time
    # (or read from the parameters) made this ~15 % slower (unrolled, not vectorised)
    for i in range(ball_cos.shape[0]):
        c = ball_cos[i]
        s = ball_sin[i]
        force = ball_contact_force(ax * c + ay * s, vx * c + vy * s, stiffness, damping,
                                   clearance)  # fmt: skip
        fx += force * c
        fy += force * s
    # and the sum back out of the cage's frame
    return fx * cos_cage - fy * sin_cage, fx * sin_cage + fy * cos_cage


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def ball_loads_of(
    relative: np.ndarray, cage_angle: np.ndarray, balls: int,
    stiffness: float, damping: float, clearance: float,
) -> np.ndarray:  # fmt: skip
    """Load of every ball (N), ``(n, balls)``, for rows ``relative = (dx, dy, dvx, dvy)``
    of inner minus outer race, by the same law as the integrator."""
    n = relative.shape[0]
    loads = np.empty((n, balls))
    for row in range(n):
        cos_cage = math.cos(cage_angle[row])
        sin_cage = math.sin(cage_angle[row])
        dx, dy, dvx, dvy = relative[row, 0], relative[row, 1], relative[row, 2], relative[row, 3]
        for i in range(balls):
            offset = 2.0 * math.pi * i / balls
            c = cos_cage * math.cos(offset) - sin_cage * math.sin(offset)
            s = sin_cage * math.cos(offset) + cos_cage * math.sin(offset)
            loads[row, i] = ball_contact_force(dx * c + dy * s, dvx * c + dvy * s, stiffness,
                                               damping, clearance)  # fmt: skip
    return loads


def cage_ratio(ball_diameter: float, pitch_diameter: float, contact_angle_deg: float) -> float:
    """Cage speed over shaft speed, outer race fixed: ``(1 - (d/D) cos(contact angle)) / 2``."""
    return 0.5 * (1.0 - ball_diameter / pitch_diameter * math.cos(math.radians(contact_angle_deg)))


@dataclass(frozen=True)
class BallBearing:
    """``balls`` Hertzian contacts of stiffness ``stiffness`` (N/m^1.5), contact
    ``damping`` (N s/m), radial ``clearance`` (m), between ``inner`` and ``outer``;
    ``cage`` names the nominal phase of the cage."""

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

    def bodies(self) -> tuple[str, ...]:
        return (self.inner, self.outer)

    def parameters(self) -> dict[str, float]:
        return {"stiffness": self.stiffness, "damping": self.damping, "clearance": self.clearance}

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
            f"{out.param('clearance')})"
        )
        out.force(i, "x", f"-{fx}")
        out.force(i, "y", f"-{fy}")
        out.force(o, "x", f"+{fx}")
        out.force(o, "y", f"+{fy}")
        for q in ("x", "y"):
            out.guard(f"deflection {q}", f"{out.pos(i, q)} - {out.pos(o, q)}")

    def loads(self, relative: np.ndarray, cage_angle: np.ndarray, include_damping: bool = True
              ) -> np.ndarray:  # fmt: skip
        """Load of every ball (N), ``(n, balls)``; see :func:`ball_loads_of`."""
        return ball_loads_of(
            np.ascontiguousarray(relative, dtype=np.float64),
            np.ascontiguousarray(cage_angle, dtype=np.float64), self.balls, self.stiffness,
            self.damping if include_damping else 0.0, self.clearance,
        )  # fmt: skip
