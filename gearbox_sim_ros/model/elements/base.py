"""What every element of the model provides, and the emitter it writes to.

An element is one physical law between two bodies (or a body and the
ground). It knows three things:

- its parameters, as named numbers (``parameters()``); they go into the
  parameter vector the compiled kernel reads, so changing a value (a new
  operating point, a fault) never changes the compiled code;
- how its force enters the equations of motion (``emit``): a few lines of
  kernel source that call the element's numba law and hand each force to the
  two bodies with opposite signs (Newton's third law by construction);
- its law itself, a numba function (``inline="always"``) in the element's
  module, which the diagnostics call too, so integrator and diagnostics share
  one implementation.

The generator (:mod:`..assemble`) only orders these lines; it knows no physics.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from ..bodies import DofLayout

#: numba options of every law: inlined into the kernel by numba itself, so the
#: kernel's machine code depends on source only, never on what numba's cache held
LAW_OPTIONS: dict[str, Any] = dict(cache=True, fastmath=True, error_model="numpy", inline="always")


class Emitter(Protocol):
    """The generator's side of :meth:`Element.emit` (see :mod:`..assemble`)."""

    #: False for the kernel that leaves out the laws of faults none of its
    #: elements has (the bearings' defect terms; see :mod:`..assemble`)
    defect_law: bool

    def pos(self, body: str, coordinate: str) -> str: ...
    def vel(self, body: str, coordinate: str) -> str: ...
    def param(self, name: str) -> str: ...
    def operating(self, name: str) -> str: ...
    def var(self, name: str) -> str: ...
    def line(self, code: str) -> None: ...
    def force(self, body: str, coordinate: str, expression: str) -> None: ...
    def phase(self, name: str) -> str: ...
    def cos_phase(self, name: str) -> str: ...
    def sin_phase(self, name: str) -> str: ...
    def table(self) -> str: ...
    def balls(self) -> int: ...
    def channel(self, name: str, expression: str, decimation: str = "fir") -> None: ...
    def event(self, expression: str) -> None: ...
    def guard(self, name: str, expression: str, every_sample: bool = False) -> None: ...


class Element(Protocol):
    """One physical element; see the module docstring."""

    name: str

    def bodies(self) -> tuple[str, ...]:
        """Names of the bodies it acts on (``None`` for the ground is left out)."""
        ...

    def parameters(self) -> dict[str, float]:
        """Its parameters by name, SI units, in a fixed order."""
        ...

    def emit(self, out: Emitter) -> None:
        """Write its force law into the kernel through ``out``."""
        ...

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """Its linearisation at its stiffest: ``(u, k, c)`` terms, each adding
        ``k u u^T`` and ``c u u^T`` to the stiffness and damping matrices."""
        ...


def table_of(element: object) -> np.ndarray | None:
    """The lookup table an element carries (a gear mesh's stiffness), if any."""
    return getattr(element, "table", None)
