"""Ball loads of the ball bearings, recomputed from recorded states.

The integrator keeps only the states; this module applies the bearing's own
law (:mod:`.elements.ball_bearing`, the very function the kernel inlines) to
states recorded with ``GearboxSimulator.advance(..., record_states=True)``
(physics.md section 5)::

    phi_i   = 2 pi i / N_b + phi_cage                  i = 0 .. N_b - 1
    delta_i = (x_s - x_h) cos(phi_i) + (y_s - y_h) sin(phi_i) - c_r
    F_i     = K_b delta_i^1.5 (+ c_b d(delta_i)/dt, never negative)   if delta_i > 0

with ``x_s, y_s`` the inner race and ``x_h, y_h`` the housing of the bearing
and ``phi_cage`` its nominal cage angle (recorded with the states as
``SimulationChunk.phases``; ``GearboxSimulator.cage_angles`` picks the columns).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .bodies import DofLayout
from .elements.ball_bearing import BallBearing

FloatArray = NDArray[np.float64]


def relative_motion(states: ArrayLike, layout: DofLayout, bearing: BallBearing) -> FloatArray:
    """Inner minus outer race: ``(n, 4)`` columns dx, dy (m), dvx, dvy (m/s)."""
    y = np.atleast_2d(np.asarray(states, dtype=float))
    n = layout.n_dof
    columns = []
    for offset in (0, n):
        for q in ("x", "y"):
            inner = layout.index(bearing.inner, q) + offset
            outer = layout.index(bearing.outer, q) + offset
            columns.append(y[:, inner] - y[:, outer])
    return np.stack(columns, axis=1)


def ball_angles(cage_angle: ArrayLike, balls: int) -> FloatArray:
    """Angle of each ball (rad), shape ``(n, balls)``: ``2 pi i / N_b + phi_cage``."""
    cage = np.asarray(cage_angle, dtype=float).reshape(-1, 1)
    return cage + 2.0 * np.pi * np.arange(balls) / balls


def ball_deflections(
    states: ArrayLike, layout: DofLayout, bearing: BallBearing, cage_angle: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    """Contact deflection (m) and its rate (m/s) of each ball, both ``(n, balls)``.

    ``delta_i`` is negative where the ball is off its races (clearance already
    subtracted); the rate is taken at a fixed cage angle, as the integrator does.
    """
    rel = relative_motion(states, layout, bearing)
    phi = ball_angles(cage_angle, bearing.balls)
    c, s = np.cos(phi), np.sin(phi)
    delta = rel[:, 0:1] * c + rel[:, 1:2] * s - bearing.clearance
    return delta, rel[:, 2:3] * c + rel[:, 3:4] * s


def ball_loads(
    states: ArrayLike,
    layout: DofLayout,
    bearing: BallBearing,
    cage_angle: ArrayLike,
    include_damping: bool = True,
) -> FloatArray:
    """Contact force of each ball (N, >= 0), shape ``(n, balls)``, by the integrator's law.

    ``include_damping``: ``True``, the force the integrator applies (Hertz plus
    contact damping, clipped at 0); ``False``, the Hertzian load
    ``K_b delta^1.5`` alone, which is what the paper plots.
    """
    relative = relative_motion(states, layout, bearing)
    cage = np.broadcast_to(np.asarray(cage_angle, dtype=float), (relative.shape[0],))
    return bearing.loads(relative, cage, include_damping)


def resultant(loads: ArrayLike, cage_angle: ArrayLike) -> FloatArray:
    """Vector sum of the ball loads on the housing (N), shape ``(n, 2)``: (x, y).

    Each ball pushes the housing along its own direction ``(cos phi_i, sin phi_i)``
    and the inner race the opposite way.
    """
    f = np.atleast_2d(np.asarray(loads, dtype=float))
    phi = ball_angles(cage_angle, f.shape[1])
    return np.stack([np.sum(f * np.cos(phi), axis=1), np.sum(f * np.sin(phi), axis=1)], axis=1)
