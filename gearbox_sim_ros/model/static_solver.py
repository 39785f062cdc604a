"""A damped Newton iteration for the static equilibrium, in numpy.

The simulator's static start used to go straight to ``scipy.optimize.root``,
and importing ``scipy.optimize`` costs a quarter of a second, more than the
whole solve: the residual (the kernel's own right-hand side) takes ~7 us a
call and the system has ~20 unknowns. This iteration needs no scipy, so a start
that converges with it never imports it; one that does not falls back to the
root finders as before (:meth:`.GearboxSimulator._static_equilibrium`).

Method (Dennis & Schnabel, *Numerical Methods for Unconstrained Optimization
and Nonlinear Equations*, 1983, ch. 5-6 and 10): Newton steps on a
forward-difference Jacobian, each shortened by backtracking until the residual
norm falls by the Armijo fraction. Where the Jacobian is singular or a short
Newton step gains nothing (the residual is only piecewise smooth: a bearing
inside its clearance or a mesh inside its backlash has no stiffness at all),
steps on the Jacobian plus a growing fraction of a reference Jacobian, the
linearised model's (every contact closed): along a direction with no stiffness
that step is the residual over the reference stiffness, so it closes the gap,
and a Newton step continues from there; then, last, Levenberg-Marquardt steps.
It stops when the caller's acceptance test holds and a further step gains
nothing, or when no step decreases the residual.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Residual = Callable[[np.ndarray], np.ndarray]

#: the fraction of the predicted decrease a shortened step must achieve (Armijo)
ARMIJO = 1e-4
#: halvings of a Newton step before giving up on it
BACKTRACKS = 30
#: damping of the Levenberg-Marquardt steps, relative to the largest diagonal of J^T J
MARQUARDT_DAMPING = tuple(10.0**e for e in range(-12, 7, 2))
#: fractions of the reference Jacobian added to the Jacobian, smallest first
REFERENCE_FRACTIONS = (1e-6, 1e-4, 1e-3, 1e-2, 1e-1, 1.0)


def forward_jacobian(residual: Residual, x: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Jacobian of ``residual`` at ``x`` (where it is ``r``) by forward differences."""
    eps = np.sqrt(np.finfo(np.float64).eps)
    jacobian = np.empty((r.size, x.size))
    for j in range(x.size):
        h = eps * max(abs(x[j]), 1.0)
        shifted = x.copy()
        shifted[j] += h
        h = shifted[j] - x[j]  # the step really taken, after rounding
        jacobian[:, j] = (residual(shifted) - r) / h
    return jacobian


def damped_newton(
    residual: Residual,
    x0: np.ndarray,
    accepted: Callable[[np.ndarray], bool],
    reference_jacobian: np.ndarray | None = None,
    max_iterations: int = 50,
) -> tuple[np.ndarray, bool]:
    """A root of ``residual`` from ``x0``: ``(x, converged)``.

    ``reference_jacobian``: a nonsingular Jacobian of a nearby smooth problem
    (the linearised model's), for the steps where the Newton step fails.
    ``accepted(x)`` is the caller's test of a solution; once it holds, the
    iteration goes on while a step still lowers the residual norm (a start as
    well converged as the arithmetic allows, not just inside the tolerance),
    for at most ``max_iterations`` Jacobians in all. Returns the best point
    seen (the lowest residual norm), and whether it passed ``accepted``.
    """
    x = np.array(x0, dtype=np.float64)
    r = residual(x)
    if not np.all(np.isfinite(r)):
        return x, False
    norm = float(np.linalg.norm(r))
    for _ in range(max_iterations):
        if norm == 0.0:
            break
        jacobian = forward_jacobian(residual, x, r)
        step = _newton_step(jacobian, r)
        moved = _line_search(residual, x, step, norm) if step is not None else None
        if moved is None and reference_jacobian is not None:
            moved = _regularised_step(residual, x, r, jacobian, reference_jacobian, norm)
        if moved is None:
            moved = _marquardt_step(residual, x, r, jacobian, norm)
        if moved is None:
            break  # no step lowers the residual: as far as this method goes
        x_new, r_new, norm_new = moved
        gaining = norm_new < 0.5 * norm  # still converging fast: a further step pays
        x, r, norm = x_new, r_new, norm_new
        if not gaining and accepted(x):
            break
    return x, accepted(x)


def _newton_step(jacobian: np.ndarray, r: np.ndarray) -> np.ndarray | None:
    try:
        step = np.linalg.solve(jacobian, -r)
    except np.linalg.LinAlgError:
        return None
    return step if np.all(np.isfinite(step)) else None


def _backtrack(
    residual: Residual, x: np.ndarray, step: np.ndarray, accept: Callable[[float, float], bool]
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """``step``, halved until ``accept(norm, t)`` holds for the residual norm at
    ``x + t step`` (None: never)."""
    t = 1.0
    for _ in range(BACKTRACKS):
        candidate = x + t * step
        r = residual(candidate)
        if np.all(np.isfinite(r)):
            value = float(np.linalg.norm(r))
            if accept(value, t):
                return candidate, r, value
        t *= 0.5
    return None


def _line_search(
    residual: Residual, x: np.ndarray, step: np.ndarray, norm: float
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The Newton step, halved until the residual norm falls enough (None: never)."""
    # along a Newton step the norm's directional derivative is -norm
    return _backtrack(residual, x, step, lambda value, t: value <= (1.0 - ARMIJO * t) * norm)


def _regularised_step(
    residual: Residual,
    x: np.ndarray,
    r: np.ndarray,
    jacobian: np.ndarray,
    reference: np.ndarray,
    norm: float,
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The step on ``jacobian + mu reference`` with the smallest ``mu`` that, at
    full length or halved, lowers the residual norm (None: none does)."""
    for mu in REFERENCE_FRACTIONS:
        step = _newton_step(jacobian + mu * reference, r)
        if step is None:
            continue
        moved = _backtrack(residual, x, step, lambda value, t: value < norm)
        if moved is not None:
            return moved
    return None


def _marquardt_step(
    residual: Residual, x: np.ndarray, r: np.ndarray, jacobian: np.ndarray, norm: float
) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The least damped Levenberg-Marquardt step that lowers the residual norm."""
    normal = jacobian.T @ jacobian
    gradient = jacobian.T @ r
    scale = float(np.max(np.diag(normal)))
    if not np.isfinite(scale) or scale <= 0.0:
        return None
    for damping in MARQUARDT_DAMPING:
        try:
            step = np.linalg.solve(normal + damping * scale * np.eye(x.size), -gradient)
        except np.linalg.LinAlgError:
            continue
        candidate = x + step
        values = residual(candidate)
        if np.all(np.isfinite(values)):
            value = float(np.linalg.norm(values))
            if value < norm:
                return candidate, values, value
    return None
