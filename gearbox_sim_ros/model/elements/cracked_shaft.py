"""Shaft between a gear body and its inner race, optionally with a breathing crack.

A simply supported shaft with the gear at mid-span acts as a spring-damper
between the gear body and the inner race of its bearing, ``K_s = 48 E I / l^3``
(physics.md section 4). A transverse crack breathes with the shaft's turn
(paper eqs 38-42)::

    f(phi) = [1 - cos(phi + theta + pi)]/2 = [1 + cos(phi + theta)]/2
    K_x = K_s - f(phi) dK_x,   K_y = K_s - f(phi) dK_y

with ``phi`` the shaft's nominal phase and ``dK = K_s (1 - I_c/I)``
(:mod:`..shaft`). Force on the inner race ``K (q_gear - q_race) + c (dq_gear - dq_race)``,
on the gear the opposite.

>>> float(breathing(1.0, 0.0, 1.0, 0.0)), float(breathing(-1.0, 0.0, 1.0, 0.0))
(1.0, 0.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..bodies import DofLayout
from .base import LAW_OPTIONS, Emitter


@nb.njit(**LAW_OPTIONS)
def breathing(cos_phase: float, sin_phase: float, cos_theta: float, sin_theta: float) -> float:
    """Open fraction of the crack, ``[1 + cos(phi + theta)]/2``, from cosines and sines."""
    return 0.5 * (1.0 + (cos_phase * cos_theta - sin_phase * sin_theta))


@dataclass(frozen=True)
class CrackedShaft:
    """``stiffness`` K_s (N/m), ``damping`` (N s/m); ``delta_kx``, ``delta_ky`` (N/m)
    lost when the crack is open; ``initial_angle`` theta (rad); ``phase`` the
    shaft's nominal phase."""

    name: str
    gear: str
    race: str
    phase: str
    stiffness: float
    damping: float
    delta_kx: float = 0.0
    delta_ky: float = 0.0
    initial_angle: float = 0.0

    def bodies(self) -> tuple[str, ...]:
        return (self.gear, self.race)

    def parameters(self) -> dict[str, float]:
        return {
            "stiffness": self.stiffness,
            "damping": self.damping,
            "delta_kx": self.delta_kx,
            "delta_ky": self.delta_ky,
            "cos_theta": math.cos(self.initial_angle),
            "sin_theta": math.sin(self.initial_angle),
        }

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """``(u, k, c)`` in x and y: uncracked (the stiffest the shaft gets), or
        (``static``) with the crack as open as it is at phase 0, where a run starts."""
        opening = 0.5 * (1.0 + math.cos(self.initial_angle)) if static else 0.0
        terms = []
        for q, dk in (("x", self.delta_kx), ("y", self.delta_ky)):
            u = np.zeros(layout.n_dof)
            u[layout.index(self.gear, q)] = 1.0
            u[layout.index(self.race, q)] = -1.0
            terms.append((u, self.stiffness - opening * dk, self.damping))
        return terms

    def emit(self, out: Emitter) -> None:
        f = out.var("open")
        out.line(
            f"{f} = breathing({out.cos_phase(self.phase)}, {out.sin_phase(self.phase)}, "
            f"{out.param('cos_theta')}, {out.param('sin_theta')})"
        )
        k, c = out.param("stiffness"), out.param("damping")
        for q, dk in (("x", "delta_kx"), ("y", "delta_ky")):
            force = out.var(q)
            out.line(
                f"{force} = spring_damper_force({out.pos(self.gear, q)} - {out.pos(self.race, q)}, "
                f"{out.vel(self.gear, q)} - {out.vel(self.race, q)}, "
                f"{k} - {f} * {out.param(dk)}, {c})"
            )
            out.force(self.gear, q, f"-{force}")
            out.force(self.race, q, f"+{force}")
            out.guard(f"deflection {q}", f"{out.pos(self.gear, q)} - {out.pos(self.race, q)}")
