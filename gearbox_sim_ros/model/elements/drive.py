"""Driving and braking torques on turning bodies.

The motor holds its shaft at speed through a speed-torque slope: its torque
on the rotation coordinate is ``s T - D dtheta/dt`` with ``s`` the sense in
which the shaft turns and ``D = J_rigid / tau`` (``J_rigid`` the inertia of
the whole rigid-body rotation seen at the motor, ``tau`` the time constant
with which it brings a speed deviation to rest). Without it the rigid-body
rotation would be neutral and drift.

The brake opposes the rotation of its shaft with a constant torque: ``-s T``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..bodies import DofLayout
from .base import Emitter


@dataclass(frozen=True)
class Motor:
    """``torque`` (N m) on ``body`` in its sense of rotation, ``speed_slope`` (N m s/rad)."""

    name: str
    body: str
    torque: float
    speed_slope: float
    sense: float = 1.0

    def bodies(self) -> tuple[str, ...]:
        return (self.body,)

    def parameters(self) -> dict[str, float]:
        return {"torque": self.sense * self.torque, "speed_slope": self.speed_slope}

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """The speed-torque slope is a damper on the rotation."""
        u = np.zeros(layout.n_dof)
        u[layout.index(self.body, "rotation")] = 1.0
        return [(u, 0.0, self.speed_slope)]

    def emit(self, out: Emitter) -> None:
        out.force(
            self.body, "rotation",
            f"+({out.param('torque')} - {out.param('speed_slope')} * "
            f"{out.vel(self.body, 'rotation')})",
        )  # fmt: skip


@dataclass(frozen=True)
class Brake:
    """Constant ``torque`` (N m) against the rotation of ``body`` (which turns in ``sense``)."""

    name: str
    body: str
    torque: float
    sense: float = -1.0

    def bodies(self) -> tuple[str, ...]:
        return (self.body,)

    def parameters(self) -> dict[str, float]:
        return {"torque": -self.sense * self.torque}

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        return []  # a constant torque

    def emit(self, out: Emitter) -> None:
        out.force(self.body, "rotation", f"+{out.param('torque')}")
