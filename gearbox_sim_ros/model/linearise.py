"""The linearised model of a description: mass, stiffness and damping matrices.

Every element contributes its own linearisation at its stiffest
(``linear_terms``: the mesh at the top of its stiffness table, shafts
uncracked, bearings under an upper bound of their load), so the largest
``|lambda|`` of the state matrix bounds the model's stiffest mode from above;
the integrator's step is chosen from it (physics.md section 7).
"""

from __future__ import annotations

import numpy as np

from .description import ModelDescription


def linearised_matrices(
    description: ModelDescription,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (n_dof x n_dof) in state order."""
    layout = description.layout
    n = layout.n_dof
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))
    for element in description.elements:
        for u, k, c in element.linear_terms(layout):
            outer = np.outer(u, u)
            stiffness += k * outer
            damping += c * outer
    return np.diag(layout.inertias()), stiffness, damping


def stiffest_mode(description: ModelDescription) -> float:
    """Largest ``|lambda|`` (rad/s) of the linearised model's state matrix."""
    mass, stiffness, damping = linearised_matrices(description)
    inv_mass = np.diag(1.0 / np.diag(mass))
    n = mass.shape[0]
    state_matrix = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-inv_mass @ stiffness, -inv_mass @ damping]]
    )
    return float(np.max(np.abs(np.linalg.eigvals(state_matrix))))
