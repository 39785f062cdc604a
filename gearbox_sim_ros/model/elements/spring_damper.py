"""Linear spring-damper between two bodies, or between a body and the ground.

Force on body ``a`` along each of its ``coordinates``::

    F_a = -(k (q_a - q_b) + c (dq_a/dt - dq_b/dt)),   F_b = -F_a

(``q_b = 0`` for the ground). Housings on their foundations and the sensor
resonators on their housings (Sawalhi & Randall 2008; physics.md section 5)
are spring-dampers.

>>> float(spring_damper_force(1e-6, 0.0, 1.51e7, 2211.0))
15.1
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from ..bodies import DofLayout
from .base import LAW_OPTIONS, Emitter


@nb.njit(**LAW_OPTIONS)
def spring_damper_force(stretch: float, rate: float, stiffness: float, damping: float) -> float:
    """``k stretch + c rate`` (N): the pull of the spring on the body at its far end."""
    return stiffness * stretch + damping * rate


@dataclass(frozen=True)
class SpringDamper:
    """``k`` (N/m) and ``c`` (N s/m), the same along each of ``coordinates``.

    ``b=None`` ties body ``a`` to the ground. ``guarded``: its stretch is one
    the divergence guard bounds (a shaft's deflection).
    """

    name: str
    a: str
    b: str | None
    stiffness: float
    damping: float
    coordinates: tuple[str, ...] = ("x", "y")
    guarded: bool = False

    def bodies(self) -> tuple[str, ...]:
        return (self.a,) if self.b is None else (self.a, self.b)

    def parameters(self) -> dict[str, float]:
        return {"stiffness": self.stiffness, "damping": self.damping}

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """``(u, k, c)`` per coordinate: the element adds ``k u u^T`` and ``c u u^T``
        to the linearised stiffness and damping matrices."""
        terms = []
        for q in self.coordinates:
            u = np.zeros(layout.n_dof)
            u[layout.index(self.a, q)] = 1.0
            if self.b is not None:
                u[layout.index(self.b, q)] = -1.0
            terms.append((u, self.stiffness, self.damping))
        return terms

    def emit(self, out: Emitter) -> None:
        k, c = out.param("stiffness"), out.param("damping")
        for q in self.coordinates:
            f = out.var(q)
            if self.b is None:
                out.line(f"{f} = spring_damper_force({out.pos(self.a, q)}, {out.vel(self.a, q)}, "
                         f"{k}, {c})")  # fmt: skip
            else:
                out.line(
                    f"{f} = spring_damper_force({out.pos(self.a, q)} - {out.pos(self.b, q)}, "
                    f"{out.vel(self.a, q)} - {out.vel(self.b, q)}, {k}, {c})"
                )
                out.force(self.b, q, f"+{f}")
            out.force(self.a, q, f"-{f}")
            if self.guarded:
                other = f" - {out.pos(self.b, q)}" if self.b is not None else ""
                out.guard(f"deflection {q}", f"{out.pos(self.a, q)}{other}")
