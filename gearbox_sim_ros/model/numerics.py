"""The integrator's step and the bounds a run must stay within (physics.md section 7).

The step belongs to the model, not to the published sample rate. An explicit
RK4 step ``dt`` is stable only while ``|lambda| dt`` stays below ~2.8 for every
mode ``lambda`` of the linearised model, and accurate only well inside that.
:func:`choose_time_step` takes the largest ``|lambda|`` of the model (its
stiffest mode; for the paper's gearbox the four sensor resonators at
16.09 kHz, zeta 0.054, ahead of the mesh mode at 6.2 kHz) and the accuracy
target ``numerics.radians_per_step`` (the angle the stiffest mode may turn in
one step, default 1.0 rad), and picks the largest step that meets it and
divides the output sample period into a whole number of steps::

    steps_per_sample = ceil(1 / (sample_rate * radians_per_step / |lambda|_max))
    dt               = 1 / (sample_rate * steps_per_sample)

At the paper's default (51.2 kHz) that is 2 steps per sample, dt = 9.77 us,
|lambda| dt = 0.987: the step the model always used there, so the default
output is unchanged. At 1 rad per step RK4 damps an undamped mode by about
(|lambda| dt)^5 / 144 of its amplitude per radian, i.e. it adds ~0.007 to the
sensor resonators' damping ratio of 0.054; the accuracy target itself is left
for a later review (see physics.md section 7).

Decimation to the output rate is one polyphase FIR stage for any ratio (see
``simulator.design_decimation_filter``): its length grows in proportion to
the ratio (about 26 taps per ratio), so its cost per integrator step, about
26 multiply-adds per channel, does not depend on the ratio; a multi-stage
cascade would save part of that, not change its order. What does grow is the
filter's history (2 L x 10 channels of float64, 17 MB at the cap), so the
ratio is capped at :data:`MAX_STEPS_PER_SAMPLE`; a configuration that needs
more (a very stiff model published at a very low rate) is rejected with that
reason.

:data:`DISPLACEMENT_BOUND` is the divergence guard's bound: a run whose
transmission error, shaft deflection (gear centre to inner race) or bearing
deflection (inner race to housing) exceeds a millimetre, or whose state is not
finite, has left the model's range of validity (teeth a module = 3 mm high,
bearing clearance 10 um) and stops with an error.

The linearised model comes from the elements themselves: each gives its own
linearisation at its stiffest (``linear_terms``: the mesh at the top of its
stiffness table, shafts uncracked, bearings under an upper bound of their
load, the motor's speed slope as a damper), so the largest ``|lambda|`` of the
state matrix bounds the model's stiffest mode from above, for any
description (the paper's gearbox, the test rig). Everything here is plain
Python on the description, so it can be called before any simulator exists
(:func:`.drivetrain.describe_config`).
"""

from __future__ import annotations

import math

import numpy as np

from .config import ConfigError, GearboxConfig
from .description import ModelDescription

#: most integrator steps per output sample (decimation ratio) accepted
MAX_STEPS_PER_SAMPLE = 4096
#: transmission error, shaft and bearing deflection beyond this end a run (m)
DISPLACEMENT_BOUND = 1e-3
#: the static deflections must leave room for the vibration: a start whose
#: static transmission error or deflection exceeds this fraction of the bound
#: is rejected up front
STATIC_FRACTION_OF_BOUND = 0.5


def linearised_matrices(
    description: ModelDescription, static: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (n_dof x n_dof) in state order.

    ``static=False``: every element at its stiffest (for the step);
    ``static=True``: as at rest at the start (every nominal phase 0: the mesh at
    its table's first entry, the crack as open as it is there), for the
    static-equilibrium guess.
    """
    layout = description.layout
    n = layout.n_dof
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))
    for element in description.elements:
        for u, k, c in element.linear_terms(layout, static):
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


def choose_time_step(
    config: GearboxConfig, description: ModelDescription
) -> tuple[float, int]:
    """Integrator step ``dt`` (s) and steps per output sample for ``config``
    (its sample rate and accuracy target) and the model ``description``.

    The reasoning is in the module docstring. Raises :class:`ConfigError` when
    the output rate would need more than :data:`MAX_STEPS_PER_SAMPLE` steps per
    sample.
    """
    fs = config.signal.sample_rate
    target = config.numerics.radians_per_step
    omega_max = stiffest_mode(description)
    largest_step = target / omega_max
    # the small tolerance keeps an exact fit (e.g. target chosen for this rate) at its ratio
    steps = max(1, math.ceil(1.0 / (fs * largest_step) * (1.0 - 1e-12)))
    if steps > MAX_STEPS_PER_SAMPLE:
        lowest = 1.0 / (MAX_STEPS_PER_SAMPLE * largest_step)
        raise ConfigError(
            f"signal.sample_rate = {fs!r} is out of range for this model: allowed >= "
            f"{math.ceil(lowest):g} Hz (its stiffest mode, {omega_max / (2 * math.pi):.0f} Hz, "
            f"needs dt <= {largest_step:.3g} s at numerics.radians_per_step = {target:g}, and "
            f"at most {MAX_STEPS_PER_SAMPLE} steps per sample are decimated)"
        )
    return 1.0 / (fs * steps), steps
