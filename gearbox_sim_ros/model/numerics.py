"""The integrator's step and the bounds a run must stay within (physics.md section 7).

The step belongs to the model, not to the published sample rate. An explicit
RK4 step ``dt`` is stable only while ``|lambda| dt`` stays below ~2.8 for every
mode ``lambda`` of the linearised model, and accurate only well inside that.
:func:`choose_sampling` takes the largest ``|lambda|`` of the model (its
stiffest mode; for the paper's gearbox the four sensor resonators at
16.09 kHz, zeta 0.054, ahead of the mesh mode at 6.2 kHz) and the accuracy
target ``numerics.radians_per_step`` (the angle the stiffest mode may turn in
one step, default 1.0 rad), and picks the model's rate: the lowest whole
multiple of :data:`MODEL_RATE_QUANTUM` (25.6 kHz) at which the stiffest mode
turns at most that angle per step::

    model_rate = 25.6 kHz * ceil(|lambda|_max / radians_per_step / 25.6 kHz)
    dt         = 1 / model_rate

For the paper's gearbox that is 102.4 kHz, dt = 9.77 us, |lambda| dt = 0.987,
at every sample rate. (The quantum keeps the ratios to the usual acquisition
rates small: 51.2 kHz is 1/2 of it, 32 kHz 5/16, 48 kHz 15/32, 44.1 kHz
441/1024.) At 1 rad per step RK4 damps an undamped mode by about
(|lambda| dt)^5 / 144 of its amplitude per radian, i.e. it adds ~0.007 to the
sensor resonators' damping ratio of 0.054 (see physics.md section 7).

Before issue 8's last part the step was the largest that divided the output
period into whole steps, so it changed with the rate (7.81 us at 32 kHz, 9.77
us at 51.2 kHz) and with it the integrator's error: bands 40-85 dB down moved
by up to 27 % between rates. With one step for every rate the rates differ only
in their output filter.

The output is the model's signal resampled by the rational factor
``up / down = sample_rate / model_rate`` (reduced to lowest terms) with one
polyphase FIR (``simulator.design_resampling_filter``): ``down`` integrator steps
per ``up`` output samples, each output a weighted sum over the filter phase it
falls on. A rate above the model's is interpolated: it carries nothing above
0.4 of the model's rate (41 kHz for the paper's gearbox), which the step does
not resolve anyway; lower ``numerics.radians_per_step`` for more. The
prototype filter has ~26 taps per unit of ``max(up, down)``, so a rate whose
ratio does not reduce to factors of at most :data:`MAX_RESAMPLING_FACTOR` is
rejected with the nearest rates that work (every whole number of hertz up to
131 072 Hz works). The filter's history holds ~26 x down/up samples of every
raw channel, so the steps per sample are capped at
:data:`MAX_STEPS_PER_SAMPLE`; a configuration that needs more (a very stiff
model published at a very low rate) is rejected with that reason.

:data:`DISPLACEMENT_BOUND` is the divergence guard's bound: a run whose
transmission error, shaft deflection (gear centre to inner race) or bearing
deflection (inner race to housing) exceeds a millimetre, or whose state is not
finite, has left the model's range of validity (teeth a module = 3 mm high,
bearing clearance 10 um) and stops with an error.

Lawson's scheme (``numerics.scheme: lawson``). The resonators are light (1 kg)
and stiff, and linear: each is a spring-damper from its housing to a body
nothing else touches. The description names those mounts ``exact``; the
kernel solves each mount's two coordinates (housing and resonator, position
and velocity) with its exact propagator ``exp(L t)`` (:func:`exact_propagators`)
and the rest with RK4 in the frame that propagator turns (Lawson 1967,
"Generalized Runge-Kutta processes for stable systems with large Lipschitz
constants"; the integrating-factor RK4 of Hochbruck & Ostermann 2010, Acta
Numerica 19, section 2.7): exact for the mounts' own motion, fourth order
for the coupling, with no step bound from them. The step then follows from
the stiffest mode of the rest (:func:`stiffest_mode` leaves the exact elements
out): the mesh mode near 6.2 kHz, 51.2 kHz at 1 rad per step. The model rate
is also at least :data:`OUTPUT_FLOOR` times the sample rate, so the output
filter has the model's signal up to its stop band (76.8 kHz at 51.2 kHz).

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
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from .config import ConfigError, GearboxConfig
from .description import ModelDescription

#: Lawson's scheme: the model's rate is at least this times the sample rate, so
#: the output filter (pass band to 0.4, stop band from 0.6 of the sample rate)
#: has the model's signal up to its stop band to work on (module docstring)
OUTPUT_FLOOR = 1.2
#: most integrator steps per output sample (down / up) accepted
MAX_STEPS_PER_SAMPLE = 4096
#: the model's rate is a whole multiple of this (Hz; module docstring)
MODEL_RATE_QUANTUM = 25600.0
#: largest up or down factor of the output resampling (the filter's size grows with it)
MAX_RESAMPLING_FACTOR = 2**17
#: transmission error, shaft and bearing deflection beyond this end a run (m)
DISPLACEMENT_BOUND = 1e-3
#: the static deflections must leave room for the vibration: a start whose
#: static transmission error or deflection exceeds this fraction of the bound
#: is rejected up front
STATIC_FRACTION_OF_BOUND = 0.5


def linearised_matrices(
    description: ModelDescription, static: bool = False, explicit_only: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, stiffness and damping matrices (n_dof x n_dof) in state order.

    ``static=False``: every element at its stiffest (for the step);
    ``static=True``: as at rest at the start (every nominal phase 0: the mesh at
    its table's first entry, the crack as open as it is there), for the
    static-equilibrium guess. ``explicit_only``: without the elements the
    integrator solves exactly (``description.exact``).
    """
    layout = description.layout
    n = layout.n_dof
    stiffness = np.zeros((n, n))
    damping = np.zeros((n, n))
    skipped = set(description.exact) if explicit_only else set()
    for element in description.elements:
        if element.name in skipped:
            continue
        for u, k, c in element.linear_terms(layout, static):
            outer = np.outer(u, u)
            stiffness += k * outer
            damping += c * outer
    return np.diag(layout.inertias()), stiffness, damping


def stiffest_mode(description: ModelDescription) -> float:
    """Largest ``|lambda|`` (rad/s) of the linearised model's state matrix, without
    the elements the integrator solves exactly (their modes set no step)."""
    mass, stiffness, damping = linearised_matrices(description, explicit_only=True)
    inv_mass = np.diag(1.0 / np.diag(mass))
    n = mass.shape[0]
    state_matrix = np.block(
        [[np.zeros((n, n)), np.eye(n)], [-inv_mass @ stiffness, -inv_mass @ damping]]
    )
    return float(np.max(np.abs(np.linalg.eigvals(state_matrix))))


@dataclass(frozen=True)
class Sampling:
    """The integrator's rate and the output's: ``up`` output samples per ``down`` steps."""

    model_rate: float  # Hz, 1 / the integrator's step
    up: int
    down: int

    @property
    def time_step(self) -> float:
        return 1.0 / self.model_rate

    @property
    def steps_per_sample(self) -> float:
        """Integrator steps per output sample (a whole number when ``up`` is 1)."""
        return self.down / self.up


def model_rate(omega_max: float, radians_per_step: float) -> float:
    """The integrator's rate (Hz) for a model whose stiffest mode is ``omega_max``
    (rad/s) at the accuracy target ``radians_per_step`` (module docstring); the
    sample rate plays no part."""
    return _whole_quanta(omega_max / radians_per_step)


def output_floor(sample_rate: float) -> float:
    """The lowest model rate (a multiple of the quantum) whose own band reaches the
    output filter's stop band, :data:`OUTPUT_FLOOR` times ``sample_rate``."""
    return _whole_quanta(OUTPUT_FLOOR * sample_rate)


def _whole_quanta(needed: float) -> float:
    """The lowest whole multiple (at least 1) of :data:`MODEL_RATE_QUANTUM` >= ``needed`` (Hz)."""
    # the small tolerance keeps an exact fit (target chosen for this rate) at its multiple
    multiple = max(1, math.ceil(needed / MODEL_RATE_QUANTUM * (1.0 - 1e-12)))
    return multiple * MODEL_RATE_QUANTUM


def _resampling_works(fs: Fraction, rate: Fraction) -> bool:
    ratio = fs / rate
    factors_ok = max(ratio.numerator, ratio.denominator) <= MAX_RESAMPLING_FACTOR
    return factors_ok and rate <= fs * MAX_STEPS_PER_SAMPLE


def choose_sampling(config: GearboxConfig, description: ModelDescription) -> Sampling:
    """The model's rate and the output resampling for ``config`` and the model
    ``description`` (module docstring).

    Raises :class:`ConfigError` when the sample rate needs more than
    :data:`MAX_STEPS_PER_SAMPLE` steps per sample, or a resampling factor above
    :data:`MAX_RESAMPLING_FACTOR`.
    """
    fs = config.signal.sample_rate
    omega_max = stiffest_mode(description)
    target = config.numerics.radians_per_step
    rate = model_rate(omega_max, target)
    if description.exact:
        rate = max(rate, output_floor(fs))
    exact_rate = Fraction(rate)
    if rate > fs * MAX_STEPS_PER_SAMPLE:
        # the lowest whole number of hertz that works on both counts
        lowest = math.ceil(rate / MAX_STEPS_PER_SAMPLE)
        while not _resampling_works(Fraction(lowest), exact_rate):
            lowest += 1
        raise ConfigError(
            f"signal.sample_rate = {fs!r} is out of range for this model: allowed >= "
            f"{lowest:g} Hz (its stiffest mode, "
            f"{omega_max / (2 * math.pi):.0f} Hz, needs a model rate of "
            f"{rate:g} Hz at numerics.radians_per_step = {target:g}, and at most "
            f"{MAX_STEPS_PER_SAMPLE} steps per sample are decimated)"
        )
    ratio = Fraction(fs) / exact_rate  # exact: both are binary floats
    if max(ratio.numerator, ratio.denominator) > MAX_RESAMPLING_FACTOR:
        around = sorted(range(math.floor(fs) - 50, math.ceil(fs) + 51), key=lambda n: abs(n - fs))
        nearest = [n for n in around if n > 0 and _resampling_works(Fraction(n), exact_rate)][:2]
        raise ConfigError(
            f"signal.sample_rate = {fs!r} is out of range for this model: allowed are rates "
            f"whose ratio to the model rate {rate:g} Hz reduces to up/down with both at most "
            f"{MAX_RESAMPLING_FACTOR} (this one is {ratio.numerator}/{ratio.denominator}); "
            f"nearest: {', '.join(f'{n:g}' for n in sorted(nearest))} Hz"
        )
    return Sampling(rate, ratio.numerator, ratio.denominator)


def exact_propagators(description: ModelDescription, dt: float, substeps: int = 1) -> np.ndarray:
    """For every exact block (:meth:`.ModelDescription.exact_blocks`), its linear
    operator ``L`` and the exact propagators ``exp(L dt / 2)``, ``exp(L dt)``,
    then the same for a sub-step ``h = dt / substeps``: ``exp(L h / 2)``,
    ``exp(L h)`` (the kernel's steps refined at a contact event, see
    :mod:`.assemble`): shape ``(n_blocks, 5, 4, 4)``, on the block's state
    ``(q_anchor, q_pendant, v_anchor, v_pendant)``.

    ``L`` is the two masses joined by the spring-damper alone. Its solution is
    the centre of mass moving uniformly and the stretch ``z = q_pendant -
    q_anchor`` ringing as a damped oscillator, ``z'' = -(k z + c z') / mu`` with
    the reduced mass ``mu``; both are solved in closed form (the oscillator by
    its eigenvectors: the centre of mass's double zero eigenvalue would make an
    eigen-decomposition of ``L`` itself singular).
    """
    inertias = description.layout.inertias()
    blocks = description.exact_blocks()
    out = np.zeros((len(blocks), 5, 4, 4))
    h = dt / substeps
    for b, (name, _, anchor, pendant) in enumerate(blocks):
        values = description.element(name).parameters()
        k, c = values["stiffness"], values["damping"]
        m_a, m_p = inertias[anchor], inertias[pendant]
        total = m_a + m_p
        mu = m_a * m_p / total
        operator = np.array([
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
            [-k / m_a, k / m_a, -c / m_a, c / m_a],
            [k / m_p, -k / m_p, c / m_p, -c / m_p],
        ])  # fmt: skip
        # (q_a, q_p, v_a, v_p) -> (centre, stretch, centre's speed, stretch rate)
        to_modal = np.array([
            [m_a / total, m_p / total, 0.0, 0.0],
            [-1.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, m_a / total, m_p / total],
            [0.0, 0.0, -1.0, 1.0],
        ])  # fmt: skip
        from_modal = np.linalg.inv(to_modal)
        relative = np.array([[0.0, 1.0], [-k / mu, -c / mu]])
        eigenvalues, vectors = np.linalg.eig(relative)
        inverse = np.linalg.inv(vectors)
        out[b, 0] = operator
        for slot, t in ((1, 0.5 * dt), (2, dt), (3, 0.5 * h), (4, h)):
            ring = (vectors @ np.diag(np.exp(eigenvalues * t)) @ inverse).real
            modal = np.array([
                [1.0, 0.0, t, 0.0],
                [0.0, ring[0, 0], 0.0, ring[0, 1]],
                [0.0, 0.0, 1.0, 0.0],
                [0.0, ring[1, 0], 0.0, ring[1, 1]],
            ])  # fmt: skip
            out[b, slot] = from_modal @ modal @ to_modal
    return out
