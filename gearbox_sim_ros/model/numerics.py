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

Everything here is plain Python on the configuration, so it can be called
before any simulator exists.
"""

from __future__ import annotations

import math

import numpy as np

from .config import ConfigError, GearboxConfig, OperatingPoint
from .geometry import GearPairGeometry
from .shaft import shaft_bending_stiffness

#: most integrator steps per output sample (decimation ratio) accepted
MAX_STEPS_PER_SAMPLE = 4096
#: transmission error, shaft and bearing deflection beyond this end a run (m)
DISPLACEMENT_BOUND = 1e-3
#: the static deflections must leave room for the vibration: a start whose
#: static transmission error or deflection exceeds this fraction of the bound
#: is rejected up front
STATIC_FRACTION_OF_BOUND = 0.5


def dof_inertias(config: GearboxConfig) -> np.ndarray:
    """Mass or moment of inertia of each degree of freedom, in DOF order (see dynamics)."""
    g = config.gears
    sup = config.support
    shaft_side = [sup.inner_race_mass] * 2 + [sup.housing_mass] * 2 + [sup.resonator_mass] * 2
    return np.array(
        [g.pinion.mass, g.pinion.mass, g.pinion.inertia, g.gear.mass, g.gear.mass, g.gear.inertia]
        + shaft_side * 2
    )


def _bearing_stiffness_bound(config: GearboxConfig, base_radius1: float) -> tuple[float, float]:
    """Upper bound of a bearing's linearised radial stiffness and damping (per axis).

    Hertz ``F = K delta^1.5`` has the slope ``1.5 K^(2/3) F^(1/3)``; taken for
    every ball at the Stribeck maximum ball load ``5 F_r / Z`` under the largest
    accepted load torque (so the step does not depend on the live load), and
    ``sum cos^2 = Z/2`` per axis.
    """
    br = config.bearing
    g = config.gears
    max_torque = OperatingPoint.__dataclass_fields__["load_torque"].metadata["limit"].high
    heavier = max(g.pinion.mass, g.gear.mass) + config.support.inner_race_mass
    radial = max_torque / base_radius1 + heavier * 9.81
    ball_load = 5.0 * radial / br.balls
    k_ball = 1.5 * br.contact_stiffness ** (2.0 / 3.0) * ball_load ** (1.0 / 3.0)
    return 0.5 * br.balls * k_ball, 0.5 * br.balls * br.contact_damping


def linearised_matrices(
    config: GearboxConfig, mesh_stiffness_max: float, mesh_damping: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (18 x 18) of the linearised model.

    Every element at its stiffest: the mesh at ``mesh_stiffness_max`` (N/m),
    the shafts uncracked, the bearings as in :func:`_bearing_stiffness_bound`.
    """
    geo = GearPairGeometry.from_config(config.gears)
    rb1, rb2 = geo.base_radius1, geo.base_radius2
    ca = math.cos(config.gears.pressure_angle)
    sa = math.sin(config.gears.pressure_angle)
    n = 18
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))

    def couple(a: int, b: int | None, k: float, c: float) -> None:
        for matrix, value in ((stiffness, k), (damping, c)):
            matrix[a, a] += value
            if b is not None:
                matrix[b, b] += value
                matrix[a, b] -= value
                matrix[b, a] -= value

    # mesh along delta = (y3 - y0) ca + (y1 - y4) sa + rb1 y2 + rb2 y5 (dynamics._rhs)
    direction = np.zeros(n)
    direction[:6] = (-ca, sa, rb1, ca, -sa, rb2)
    stiffness += mesh_stiffness_max * np.outer(direction, direction)
    damping += mesh_damping * np.outer(direction, direction)
    k_shaft = shaft_bending_stiffness(
        config.material.youngs_modulus, config.shaft.diameter, config.shaft.span
    )
    k_bearing, c_bearing = _bearing_stiffness_bound(config, rb1)
    sup = config.support
    for gear_x, race_x in ((0, 6), (3, 12)):
        housing_x, sensor_x = race_x + 2, race_x + 4
        for axis in (0, 1):
            couple(gear_x + axis, race_x + axis, k_shaft, config.shaft.damping)
            couple(race_x + axis, housing_x + axis, k_bearing, c_bearing)
            couple(housing_x + axis, None, sup.housing_stiffness, sup.housing_damping)
            couple(sensor_x + axis, housing_x + axis, sup.resonator_stiffness,
                   sup.resonator_damping)  # fmt: skip
    return np.diag(dof_inertias(config)), stiffness, damping


def stiffest_mode(config: GearboxConfig, mesh_stiffness_max: float, mesh_damping: float) -> float:
    """Largest ``|lambda|`` (rad/s) of the linearised model's state matrix."""
    mass, stiffness, damping = linearised_matrices(config, mesh_stiffness_max, mesh_damping)
    inv_mass = np.diag(1.0 / np.diag(mass))
    n = mass.shape[0]
    state_matrix = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-inv_mass @ stiffness, -inv_mass @ damping]]
    )
    return float(np.max(np.abs(np.linalg.eigvals(state_matrix))))


def choose_time_step(
    config: GearboxConfig, mesh_stiffness_max: float, mesh_damping: float
) -> tuple[float, int]:
    """Integrator step ``dt`` (s) and steps per output sample for ``config``.

    ``mesh_stiffness_max`` is the largest value of the healthy mesh stiffness
    table (N/m) and ``mesh_damping`` the mesh damping coefficient (N s/m), as
    the simulator uses them. The reasoning is in the module docstring. Raises
    :class:`ConfigError` when the output rate would need more than
    :data:`MAX_STEPS_PER_SAMPLE` steps per sample.
    """
    fs = config.signal.sample_rate
    target = config.numerics.radians_per_step
    omega_max = stiffest_mode(config, mesh_stiffness_max, mesh_damping)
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
