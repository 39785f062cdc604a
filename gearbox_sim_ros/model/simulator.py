"""Chunked simulation: the public face of the model.

>>> from gearbox_sim_ros.model import GearboxSimulator, GearboxConfig
>>> sim = GearboxSimulator(GearboxConfig())          # the paper's gearbox
>>> chunk = sim.advance(5120)                        # 0.1 s at 51.2 kHz
>>> chunk.accel.shape
(5120, 4)

Each :meth:`GearboxSimulator.advance` continues exactly where the previous one
stopped: integrator state, nominal phases and the anti-alias filter's history
are carried over, so a run cut into chunks equals the same run in one piece.
Operating point and faults may change between chunks with
:meth:`GearboxSimulator.update`; geometry and sampling are fixed for the life
of a simulator.

Output sampling: the model is integrated at its own rate, the one its
stiffest mode allows (:func:`.numerics.choose_sampling`, the same whatever the
sample rate), and resampled to the published rate by a linear-phase polyphase
FIR (Kaiser window, pass band to 0.4 fs, at least ``FIR_STOPBAND_DB`` down
from 0.6 fs, so nothing that folds into the pass band survives; for a rate
above the model's, 0.4 and 0.6 of the model's rate). Every channel goes
through the same filter, so all channels share one fixed delay of
``filter_delay`` seconds, like the anti-alias filter of a real acquisition
system.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import math
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import bearings, drivetrain, numerics
from .assemble import Kernel, kernel_for, needs_defect_law
from .config import (
    BearingDefect,
    ConfigError,
    CrackFault,
    GearboxConfig,
    OperatingPoint,
    SpallFault,
    validate,
)
from .description import ModelDescription
from .drivetrain import ACCEL_CHANNELS, SPEED_TIME_CONSTANT
from .elements import BallBearing, Brake, GearMesh, Motor
from .geometry import GearPairGeometry, characteristic_frequencies
from .manufacturing import ToothErrors
from .profiles import OperatingProfile
from .static_solver import damped_newton
from .stiffness import StiffnessTable, has_tooth_fault

__all__ = [
    "ACCEL_CHANNELS",
    "SPEED_TIME_CONSTANT",
    "DivergenceError",
    "GearboxSimulator",
    "SimulationError",
    "SimulatorState",
    "StaticEquilibriumError",
]

MESH_CHANNELS = ("mesh_force", "mesh_stiffness", "transmission_error")
_CONSTANT = np.empty(0)  # the kernel's "no profile": speed and load as configured
MESH_UNITS = ("N", "N/m", "m")
#: the anti-alias filter's stop band (dB). At 100 dB every band of the paper's
#: gearbox would stay within 1 % across rates (at 80, bands 100 dB down move 2 %
#: at 32 kHz from what folds onto them), but it also uncovers what the default
#: step does not resolve near 20 kHz (README, Numerics): that waits for issue 14
FIR_STOPBAND_DB = 80.0
#: what the Kaiser design is asked for: its formulas land ~1 dB short, so 3 dB more
_KAISER_ATTENUATION_DB = FIR_STOPBAND_DB + 3.0


class SimulationError(RuntimeError):
    """The model could not produce a physical result for a configuration."""


#: a start is accepted when its largest residual force is below this fraction
#: of the static mesh force T_1 / r_b1
STATIC_RESIDUAL = 1e-6
#: model time of the damped settling run at rest (s): the slowest decay, the
#: housings' (~150 Hz, zeta ~0.1), is 1e-6 in ~0.13 s
SETTLING_TIME = 0.5
#: the settling run may overshoot past the guard's bound on its way (a load
#: applied at once); it only stops on a non-finite state or beyond this (m)
SETTLING_BOUND = 1.0


class StaticEquilibriumError(SimulationError):
    """No static equilibrium could be found for a configuration."""


class DivergenceError(SimulationError):
    """The divergence guard stopped a run: its state left the model's range.

    The simulator is back where it was before the chunk that diverged
    (nothing of it was produced); ``sample_index`` is the first bad sample.
    """

    def __init__(self, message: str, sample_index: int = -1) -> None:  # default: unpickling
        super().__init__(message)
        self.sample_index = sample_index

    def __reduce__(self):  # across processes (sweep and report workers) with its index
        return (type(self), (str(self), self.sample_index))


def configuration_text(config: GearboxConfig) -> str:
    """The live part of a configuration in one line, for error messages."""
    op = config.operating
    sp = config.fault.spall
    cr = config.fault.crack
    parts = [f"speed {op.speed_rpm:g} rpm", f"load {op.load_torque:g} N m"]
    if sp.active:
        parts.append(
            f"spall {sp.length * 1e3:g} x {sp.width * 1e3:g} x {sp.depth * 1e3:g} mm at "
            f"{sp.position * 1e3:g} mm on {sp.gear} tooth {sp.tooth}"
        )
    if cr.active:
        parts.append(f"crack {cr.angle_deg:g} deg (initial angle {cr.initial_angle_deg:g} deg)")
    bd = config.fault.bearing
    if bd.active:
        parts.append(
            f"bearing {bd.bearing} {bd.kind} defect {bd.width * 1e3:g} mm wide x "
            f"{bd.depth * 1e3:g} mm deep at {bd.angle_deg:g} deg (slip {bd.slip:g})"
        )
    tc, ch, mt = config.fault.tooth_crack, config.fault.tooth_chip, config.fault.missing_tooth
    if tc.active:
        parts.append(
            f"root crack {tc.depth * 1e3:g} mm at {tc.angle_deg:g} deg on {tc.gear} "
            f"tooth {tc.tooth}"
        )
    if ch.active:
        parts.append(f"{ch.gear} tooth {ch.tooth} chipped {ch.chip * 1e3:g} mm")
    if mt.active:
        parts.append(f"{mt.gear} tooth {mt.tooth} missing")
    if not any(f.active for f in (sp, cr, bd, tc, ch, mt)):
        parts.append("healthy")
    made = config.manufacturing
    parts.append(
        "ideal teeth" if made.ideal
        else f"ISO 1328 grade {made.accuracy_grade} errors (seed {made.seed})"
    )  # fmt: skip
    parts.append(f"sample rate {config.signal.sample_rate:g} Hz")
    parts.append(f"noise {config.signal.noise_std:g} m/s^2")
    return ", ".join(parts)


@dataclass(frozen=True)
class SimulationChunk:
    """Samples of one chunk; every array has one row per output sample."""

    first_sample_index: int
    sample_rate: float
    accel: np.ndarray  # (n, 4) sensor accelerations, m/s^2
    mesh_force: np.ndarray  # (n,) N
    mesh_stiffness: np.ndarray  # (n,) N/m
    transmission_error: np.ndarray  # (n,) m
    pinion_angle: np.ndarray  # (n,) rad, in [0, 2 pi)
    tacho: np.ndarray  # (n,) 1.0 at the first sample of each pinion revolution
    states: np.ndarray | None = None  # (n, 2 n_dof) positions then velocities (unfiltered)
    phases: np.ndarray | None = None  # (n, n_phases) nominal shaft and cage angles (rad)

    @property
    def n_samples(self) -> int:
        return int(self.accel.shape[0])

    def channels(self) -> dict[str, np.ndarray]:
        """Every signal by name (accelerations first)."""
        named = {name: self.accel[:, i] for i, name in enumerate(ACCEL_CHANNELS)}
        named.update(
            mesh_force=self.mesh_force,
            mesh_stiffness=self.mesh_stiffness,
            transmission_error=self.transmission_error,
            pinion_angle=self.pinion_angle,
            tacho=self.tacho,
        )
        return named


def decimation_filter_length(steps_per_sample: int) -> int:
    """Kaiser's shortest odd length of :func:`design_decimation_filter` (taps)."""
    if steps_per_sample == 1:
        return 1
    width = 0.2 / (0.5 * steps_per_sample)  # of the internal Nyquist frequency
    return int(math.ceil((_KAISER_ATTENUATION_DB - 7.95) / 2.285 / (np.pi * width) + 1)) | 1


def design_decimation_filter(steps_per_sample: int, n_taps: int | None = None) -> np.ndarray:
    """Linear-phase low-pass FIR for decimating by ``steps_per_sample``.

    Pass band to 0.4 of the output rate, stop band from 0.6 of it with at least
    :data:`FIR_STOPBAND_DB` attenuation (scipy's Kaiser-window design); odd
    length so its delay is a whole number of integrator steps: the shortest
    (:func:`decimation_filter_length`) unless ``n_taps`` (odd, not shorter) asks
    for more, which only narrows the transition band. For a factor ``f`` it is
    also the prototype of a rational resampler whose larger factor is ``f``
    (:func:`design_resampling_filter`).
    """
    shortest = decimation_filter_length(steps_per_sample)
    n_taps = shortest if n_taps is None else n_taps
    if n_taps % 2 == 0 or n_taps < shortest:
        raise ValueError(f"n_taps = {n_taps}: must be odd and at least {shortest}")
    if steps_per_sample == 1:
        return np.ones(1) if n_taps == 1 else np.eye(1, n_taps, (n_taps - 1) // 2)[0]
    # Written out with numpy (its own I0, numpy.i0) rather than scipy.signal.firwin and
    # scipy.special.i0, whose imports cost more than the rest of a start-up; the taps
    # equal scipy.signal's to the last bit or two (numpy's I0 rounds its exp differently
    # at a few percent of the points; test_startup.py compares them). Formulas: Kaiser
    # (1974), as in scipy.signal.kaiserord / kaiser_beta / firwin.
    i0 = np.i0

    nyquist_internal = 0.5 * steps_per_sample  # in units of the output rate
    beta = 0.1102 * (_KAISER_ATTENUATION_DB - 8.7)  # attenuation > 50 dB
    cutoff = 0.5 / nyquist_internal  # of the internal Nyquist frequency
    m = np.arange(0, n_taps, dtype=np.float64) - 0.5 * (n_taps - 1)
    h = cutoff * np.sinc(cutoff * m)
    k = np.arange(0, n_taps)
    centre = (n_taps - 1) / 2.0
    h *= i0(beta * np.sqrt(1 - ((k - centre) / centre) ** 2.0)) / i0(beta)
    return h / np.sum(h * np.cos(np.pi * m * 0.0))  # unit gain at 0 Hz


class ResamplingFilter(NamedTuple):
    """A polyphase filter (:func:`design_resampling_filter`)."""

    phases: np.ndarray  # (up, L): phase r's taps, oldest input first
    centres: np.ndarray  # (up,) int64: index in the L nearest the filter's centre
    delay_samples: float  # output sample m shows the signal of output time m - this


def resampling_prototype_length(up: int, down: int) -> tuple[int, float]:
    """``(taps, delay)`` of the resampler's prototype, the delay in output samples:
    output sample ``m`` shows the model's signal at output time ``m - delay``.

    Output sample ``m`` is taken once the integrator has reached ``(m + 1) down / up``
    steps, and the newest entry of the filter's history is the raw channels at the
    start of the last step; a prototype centred ``c`` of its samples (``c / up``
    steps) before the output thus shows the signal of ``c / up + 1 - down / up``
    steps before ``m / fs``, ``delay = (c + up - down) / down`` samples.

    A decimation (``up = 1``) gets a prototype lengthened from
    :func:`decimation_filter_length` until that is a whole number ``D`` of samples,
    ``c = (D + 1) down - 1``; ``D`` then hardly depends on the step (13 at 51.2 kHz for
    2 to 32 steps per sample), so runs at different steps line up sample for sample,
    as the convergence comparisons need: with the shortest filter the delay moved
    by 1.7 steps between the default step and a sixteenth of it, which put 1.8 m/s^2
    of time shift into the comparison of a 3.9 m/s^2 RMS signal. A rational
    resampler keeps the shortest prototype and its fractional delay: lengthening
    it moves where the 80 dB side lobes fall on the images that the polyphase
    rows fold back, which moved bands 81 dB down at 44.1 and 48 kHz by 1.3-1.7 %
    (test_time_step.py's spectra).
    """
    length = decimation_filter_length(max(up, down))
    if up == 1 and down > 1:
        whole = -(-((length - 1) // 2 + 1) // down) - 1
        length = 2 * ((whole + 1) * down - 1) + 1
    centre = (length - 1) // 2
    return length, (centre + up - down) / down


def design_resampling_filter(up: int, down: int) -> ResamplingFilter:
    """Polyphase filter for resampling by ``up / down`` (lowest terms).

    The prototype is :func:`design_decimation_filter` for ``max(up, down)`` at
    ``up`` times the integrator's rate (pass band to 0.4 of the lower of the
    two rates, stop band from 0.6 of it), of the length of
    :func:`resampling_prototype_length`. Of the returned filter,
    ``phases[r]`` (``up`` rows of ``L`` taps, oldest input first) weights the
    last ``L`` integrator samples for an output that falls ``r / up`` of a step
    after the newest, each row scaled to unit gain at 0 Hz (so a constant stays
    exactly constant); ``centres[r]`` is the index in those ``L`` nearest the
    filter's centre. For ``up = 1`` the one row is the decimation filter itself.
    """
    length, delay = resampling_prototype_length(up, down)
    prototype = design_decimation_filter(max(up, down), length)
    if up == 1:
        half = (len(prototype) - 1) // 2
        return ResamplingFilter(prototype[None, :].copy(), np.array([half]), delay)
    n_taps = -(-len(prototype) // up)
    padded = np.zeros(n_taps * up)
    padded[: len(prototype)] = prototype
    r = np.arange(up)[:, None]
    newest_first = padded[r + np.arange(n_taps)[None, :] * up]  # tap j weights x[n - j]
    phases = newest_first[:, ::-1] / newest_first.sum(axis=1, keepdims=True)
    # phase r's output lies r / up of a step after the newest input, the filter's
    # centre (N - 1) / 2 prototype samples before it
    centre = (len(prototype) - 1) / 2.0
    centres = n_taps - 1 - np.rint((centre - np.arange(up)) / up).astype(np.int64)
    return ResamplingFilter(np.ascontiguousarray(phases), np.clip(centres, 0, n_taps - 1), delay)


@dataclass
class SimulatorState:
    """Everything a simulator carries from one sample to the next (scipy's ``zi``/``zf``).

    Take it with ``sim.checkpoint()`` (a copy), put it back with
    ``sim.restore(s)``; a restored simulator continues exactly, bit for bit, as the one it was
    taken from (with the same configuration). Run the same state with and
    without a fault to see what the fault alone does (:func:`fault_response`).
    """

    y: np.ndarray  # positions, then velocities, in the description's state order
    phases: np.ndarray  # nominal phases (rad), wrapped to [0, 2 pi)
    history: np.ndarray  # anti-alias filter ring (2 taps, raw channels)
    history_pos: int
    sample_index: int
    tacho_previous_angle: float
    rng: dict  # numpy bit-generator state of the measurement noise
    topology: str  # the kernel topology it belongs to
    resampling_phase: int = 0  # where the next output falls between steps (units of 1/up)

    def copy(self) -> SimulatorState:
        return SimulatorState(
            self.y.copy(), self.phases.copy(), self.history.copy(), self.history_pos,
            self.sample_index, self.tacho_previous_angle, copy.deepcopy(self.rng), self.topology,
            self.resampling_phase,
        )  # fmt: skip

    def save(self, path: str | Path) -> None:
        """Write to an ``.npz`` file (exact: float64 arrays, the rng state as JSON)."""
        np.savez(
            path, y=self.y, phases=self.phases, history=self.history,
            history_pos=self.history_pos, sample_index=self.sample_index,
            tacho_previous_angle=self.tacho_previous_angle,
            rng=json.dumps(self.rng), topology=self.topology,
            resampling_phase=self.resampling_phase,
        )  # fmt: skip

    @classmethod
    def load(cls, path: str | Path) -> SimulatorState:
        with np.load(path) as f:
            return cls(
                f["y"].copy(), f["phases"].copy(), f["history"].copy(), int(f["history_pos"]),
                int(f["sample_index"]), float(f["tacho_previous_angle"]),
                json.loads(str(f["rng"])), str(f["topology"]),
                int(f["resampling_phase"]) if "resampling_phase" in f else 0,
            )  # fmt: skip


class GearboxSimulator:
    """The gearbox model (a :class:`ModelDescription` built from the
    configuration, see :mod:`.drivetrain`) advanced in chunks of output samples.

    Parameters
    ----------
    config : the model configuration (validated again here).
    warmup : model time (s) simulated and discarded before sample 0, so the
        run starts in steady state (static equilibrium, then settling).
    """

    def __init__(
        self, config: GearboxConfig, warmup: float = 0.1,
        tooth_errors: ToothErrors | None = None,
    ) -> None:  # fmt: skip
        validate(config)
        #: held around every call of the compiled kernel while it advances the run
        #: (the kernel runs without the GIL); a fleet gives its gearboxes one
        #: semaphore with a slot per core (ros/fleet.py), so no more kernels run at
        #: once than there are cores to run them
        self.kernel_slots: AbstractContextManager = nullcontext()
        #: integrator steps taken again in sub-steps because a contact opened or
        #: closed within them (:mod:`.assemble`), since the simulator was made
        self.refined_steps = 0
        self._initial_config = config
        self._initial_tooth_errors = tooth_errors
        self._tooth_errors = tooth_errors
        self._warmup = warmup
        self.geometry = GearPairGeometry.from_config(config.gears)
        self._stiffness_models = drivetrain.mesh_models(config)
        self._healthy_tables = [m.table(None) for m in self._stiffness_models]
        self.healthy_mean_stiffness = float(self._healthy_tables[-1].mean)
        # the step from the healthy model (faults only soften it), fixed for life
        self._sampling = numerics.choose_sampling(
            config, drivetrain.describe(config)  # faults only soften the mesh
        )
        self._time_step = self._sampling.time_step
        resampling = design_resampling_filter(self._sampling.up, self._sampling.down)
        self._fir, self._fir_centre = resampling.phases, resampling.centres
        self._filter_delay = resampling.delay_samples / config.signal.sample_rate
        self._profile: OperatingProfile | None = None
        self._set_config(config)  # also picks the kernel
        self._ball_cos, self._ball_sin = Kernel.ball_trig(self._description)
        self._y: np.ndarray  # the integrator state, set by reset()
        self.reset()

    # ------------------------------------------------------------ properties

    @property
    def config(self) -> GearboxConfig:
        return self._config

    @property
    def description(self) -> ModelDescription:
        """The model as bodies, elements and sensors, with the values in effect."""
        return self._description

    @property
    def kernel_path(self) -> Path:
        """The generated kernel's source file (in the cache directory)."""
        return self._kernel.path

    @property
    def sample_rate(self) -> float:
        return self._config.signal.sample_rate

    @property
    def sample_index(self) -> int:
        """Index of the next output sample."""
        return self._sample_index

    @property
    def time(self) -> float:
        """Time of the next output sample since the start of the run (s)."""
        return self._sample_index / self.sample_rate

    @property
    def static_state(self) -> np.ndarray:
        """Copy of the static equilibrium the run started from (before the warm-up)."""
        return self._static_state.copy()

    @property
    def time_step(self) -> float:
        """Integrator step (s): 1 / the model's rate (:func:`.numerics.choose_sampling`)."""
        return self._time_step

    @property
    def sampling(self) -> numerics.Sampling:
        """The model's rate and the output resampling (``up`` samples per ``down`` steps)."""
        return self._sampling

    @property
    def steps_per_sample(self) -> float:
        """Integrator steps per output sample, ``down / up`` (whole when ``up`` is 1)."""
        return self._sampling.steps_per_sample

    @property
    def filter_delay(self) -> float:
        """Delay of the anti-alias filter, the same on every channel (s): output
        sample ``m`` shows the model at ``m / fs - filter_delay``; a whole number of
        samples, nearly independent of the step (:func:`resampling_prototype_length`)."""
        return self._filter_delay

    @property
    def stiffness_table(self) -> StiffnessTable:
        """The studied pair's mesh stiffness table in use (see :mod:`.stiffness`)."""
        return self._tables[-1]

    def characteristic_frequencies(self) -> dict[str, float]:
        return characteristic_frequencies(self._config)

    # ------------------------------------------------------------ operating profile

    @property
    def profile(self) -> OperatingProfile | None:
        """The speed and load profile in effect (``None``: the configured operating point)."""
        return self._profile

    def set_profile(self, profile: OperatingProfile | None) -> None:
        """Follow ``profile`` (times in s since sample 0) from the next sample on.

        The kernel samples it at every output-sample boundary, linear in between
        (:mod:`.profiles`, :mod:`.assemble`); the configured operating point stays
        the reference its factors are taken against (and what the static start
        and warm-up use), so it may change too without a jump. ``None``: back to
        the configured point. Like a configuration change, it is a control input,
        not part of :class:`SimulatorState`.
        """
        self._profile = profile

    def operating_at(self, sample_index: int | None = None) -> tuple[float, float]:
        """Motor speed set-point (rpm) and load torque (N m) at a sample (default: the next)."""
        index = self._sample_index if sample_index is None else sample_index
        op = self._config.operating
        if self._profile is None:
            return op.speed_rpm, op.load_torque
        t = np.array([index / self.sample_rate])
        return float(self._profile.speed_rpm(t)[0]), float(self._profile.load_torque(t)[0])

    def _profile_factors(self, first: int, n_samples: int) -> tuple[np.ndarray, np.ndarray]:
        """Speed and load factors of the configured point at the ``n_samples + 1``
        sample boundaries from sample ``first`` (empty: constant, the fast path)."""
        if self._profile is None or self._warming_up:
            return _CONSTANT, _CONSTANT
        op = self._config.operating
        t = (first + np.arange(n_samples + 1)) / self.sample_rate
        speed = self._profile.speed_rpm(t)
        load = self._profile.load_torque(t)
        if np.all(speed == op.speed_rpm) and np.all(load == op.load_torque):
            return _CONSTANT, _CONSTANT
        return speed / op.speed_rpm, load / op.load_torque

    # ------------------------------------------------------------ state

    @property
    def state(self) -> np.ndarray:
        """Copy of the integrator state now: positions, then velocities, in the
        description's state order (``description.layout.names()``)."""
        return self._y.copy()

    def checkpoint(self) -> SimulatorState:
        """Everything this simulator carries forward, as a copy (scipy's ``zf``)."""
        return SimulatorState(
            self._y.copy(), self._phases.copy(), self._history.copy(),
            int(self._history_pos[0]), self._sample_index, self._tacho_previous_angle,
            copy.deepcopy(dict(self._rng.bit_generator.state)), self._kernel.topology,
            int(self._history_pos[1]),
        )  # fmt: skip

    def restore(self, state: SimulatorState) -> None:
        """Continue from ``state`` (scipy's ``zi``); it is copied, not kept."""
        if state.topology != self._kernel.topology or state.y.shape != self._y.shape:
            raise ValueError("this state belongs to a model of another topology")
        self._y = state.y.astype(np.float64, copy=True)
        self._phases = state.phases.astype(np.float64, copy=True)
        self._history = state.history.astype(np.float64, copy=True)
        self._history_pos = np.array(
            [state.history_pos, state.resampling_phase], dtype=np.int64
        )
        self._sample_index = int(state.sample_index)
        self._tacho_previous_angle = float(state.tacho_previous_angle)
        self._rng = np.random.default_rng()
        self._rng.bit_generator.state = copy.deepcopy(state.rng)

    # ------------------------------------------------------------ set-up

    def _set_config(self, config: GearboxConfig) -> None:
        """Tables, description and parameter vector for ``config`` (same topology)."""
        tables = list(self._healthy_tables)
        if has_tooth_fault(config.fault):
            # the table over one pinion revolution holds the pinion's tooth faults
            # only (a gear tooth's is not periodic in it); the mesh takes them all
            on_gear = {
                name: getattr(config.fault, name) for name in
                ("spall", "tooth_crack", "tooth_chip", "missing_tooth")
                if getattr(config.fault, name).gear != "pinion"
            }  # fmt: skip
            faults = dataclasses.replace(
                config.fault, **{n: type(f)() for n, f in on_gear.items()}
            )
            tables[-1] = self._stiffness_models[-1].table(None, faults=faults)
        self._tables = tables
        self._description = drivetrain.describe(config, self._tooth_errors)
        # the kernel without the bearings' defect law while no defect is active
        # (assemble.generate_source: the same samples, faster), else the one with it;
        # both of a topology take the same state and arguments
        substeps = config.numerics.event_substeps
        self._kernel: Kernel = kernel_for(
            self._description, needs_defect_law(self._description), substeps
        )
        self._params = self._kernel.parameter_vector(self._description)
        self._table_values = Kernel.tables(self._description)
        # Lawson's scheme: the exact blocks' propagators at this step (empty for RK4)
        self._exact = numerics.exact_propagators(self._description, self._time_step, substeps)
        self._config = config

    def reset(self) -> None:
        """Back to the configuration given at construction, sample 0, steady state."""
        self._tooth_errors = self._initial_tooth_errors
        self._set_config(self._initial_config)
        self._rng = np.random.default_rng(self._config.signal.seed)
        self._phases = np.zeros(self._kernel.n_phases)
        self._y = self._static_equilibrium()
        self._static_state = self._y.copy()
        n_taps = self._fir.shape[1]
        self._history = np.zeros((2 * n_taps, self._kernel.n_raw))
        self._history_pos = np.zeros(2, dtype=np.int64)
        self._sample_index = 0
        self._tacho_previous_angle = 0.0
        self._warming_up = False
        if self._warmup > 0.0:
            # also fills the filter history, so sample 0 is already clean
            self._warming_up = True
            try:
                self.advance(max(1, round(self._warmup * self.sample_rate)))
            finally:
                self._warming_up = False
            self._sample_index = 0

    def derivative(self, y: np.ndarray, elapsed: float = 0.0) -> np.ndarray:
        """Time derivative of state ``y`` at ``elapsed`` seconds from now.

        The nominal phases advance at their speeds; this is the right-hand side
        the integrator uses, for reference solvers and checks.
        """
        n_phases = self._kernel.n_phases
        return self._derivative_at(y, self._phases + self._params[:n_phases] * elapsed)

    def _derivative_at(
        self, y: np.ndarray, phases: np.ndarray, params: np.ndarray | None = None
    ) -> np.ndarray:
        """Time derivative of ``y`` at the nominal ``phases`` (rad)."""
        trig = np.column_stack((np.cos(phases), np.sin(phases))).ravel()
        dydt = np.empty(self._kernel.n_state)
        scratch = np.empty(self._kernel.n_raw)
        self._kernel.module.rhs(
            np.ascontiguousarray(y, dtype=np.float64), np.ascontiguousarray(phases, dtype=float),
            trig, self._params if params is None else params, self._table_values,
            self._ball_cos, self._ball_sin, dydt, scratch,
        )  # fmt: skip
        return dydt

    def _accelerations(self, y: np.ndarray) -> np.ndarray:
        """Accelerations at rest at the start (every nominal phase 0, as the
        static equilibrium and the run's start take them; no rate of the
        meshes' kinematic excitations, :meth:`_params_at_rest`)."""
        n_dof = self._description.layout.n_dof
        phases = np.zeros(self._kernel.n_phases)
        return self._derivative_at(y, phases, self._params_at_rest())[n_dof:]

    def _params_at_rest(self) -> np.ndarray:
        """The parameters with every mesh's excitation rates at zero: the whirl's
        and the eccentricities' (their nominal-speed rates, which the damping of
        a pair in contact takes). At rest nothing sweeps the runout past the
        teeth; with those rates a pair's force would jump by ``c de/dt`` as its
        gap closes, and at a light load (the mesh force of the order of that
        jump) there would be no position that balances it."""
        k = self._kernel
        p = self._params.copy()
        for mesh in self._description.elements_of(GearMesh):
            for key in ("whirl_rate", "whirl_rate_quadrature", "omega_driver", "omega_driven"):
                p[k.params.offsets[(mesh.name, key)]] = 0.0
        return p

    # ------------------------------------------------------------ static start

    def _fixed_rotation(self) -> int:
        """The rotation held at 0: the last shaft's (the rigid-body rotation is
        neutral, so its torque balance repeats the others' and is dropped)."""
        meshes = self._description.elements_of(GearMesh)
        return self._description.layout.index(meshes[-1].driven, "rotation")

    def _static_equilibrium(self) -> np.ndarray:
        """Positions where every force balances at rest (last shaft's angle held at 0).

        Solved by a damped Newton iteration (:mod:`.static_solver`, no scipy:
        its import costs more than the solve), from the linearised model's
        deflections, then from the nominal mesh deflections. If that does not
        converge, by Powell's hybrid method, then Levenberg-Marquardt (the
        bearings' clearance and the tabulated mesh stiffness make the residual
        only piecewise smooth, and hybr stalls at some crack angles); if neither
        does, in load steps, then a damped settling run at rest from the best
        guess, polished by the root finder. A start whose
        residual force is not below :data:`STATIC_RESIDUAL` of the static mesh
        force raises :class:`StaticEquilibriumError`, and one whose static
        transmission error or deflections leave no room for vibration inside
        the divergence guard's bound raises :class:`ConfigError`.
        """
        d = self._description
        layout = d.layout
        fixed = self._fixed_rotation()
        free = np.array([i for i in range(layout.n_dof) if i != fixed])
        guess = np.zeros(layout.n_state)
        # start from each mesh's deflection under the nominal load, output side first
        meshes = d.elements_of(GearMesh)
        torques = [self._config.operating.load_torque]
        for mesh in meshes[:-1]:
            torques.append(torques[-1] * mesh.base_radius_driven / mesh.base_radius_driver)
        for mesh, torque in zip(reversed(meshes), reversed(torques), strict=True):
            delta = torque / mesh.base_radius_driver / mesh.table[0]
            driven = guess[layout.index(mesh.driven, "rotation")]
            guess[layout.index(mesh.driver, "rotation")] = (
                delta / mesh.sense - mesh.base_radius_driven * driven
            ) / mesh.base_radius_driver
        tolerance = STATIC_RESIDUAL * self._static_mesh_force()
        best = guess
        linear = self._linear_static_guess(free)
        attempts = (
            # the linear model's start first: from the nominal deflections alone (no
            # translation) Newton often stalls with a mesh or bearing out of contact
            lambda: self._solve_static(linear, free, "newton"),
            lambda: self._solve_static(guess, free, "newton"),
            lambda: self._solve_static(guess, free, "hybr"),
            lambda: self._solve_static(linear, free, "hybr"),
            lambda: self._solve_static(linear, free, "lm"),
            lambda: self._solve_in_load_steps(linear, free),
            lambda: self._solve_static(self._settle_at_rest(linear), free, "lm"),
        )
        for attempt in attempts:
            y = attempt()
            if self.static_residual(y) < self.static_residual(best):
                best = y
            if self.static_residual(best) < tolerance:
                self._check_static_room(best)
                return best
        raise StaticEquilibriumError(
            f"no static equilibrium found: residual force {self.static_residual(best):.3g} N "
            f"after root finding, load stepping and a damped settling run (allowed < "
            f"{tolerance:.3g} N, "
            f"{STATIC_RESIDUAL:g} of the static mesh force); configuration: "
            f"{configuration_text(self._config)}"
        )

    def _linear_static_guess(self, free: np.ndarray) -> np.ndarray:
        """Static deflections of the linearised model (:mod:`.numerics`, every
        element as at rest at the start): gravity, the motor and brake torques
        and the whirl offsets; a start inside the meshes' contact."""
        d = self._description
        layout = d.layout
        _, stiffness, _ = numerics.linearised_matrices(d, static=True)
        load = np.zeros(layout.n_dof)
        for i in layout.translations():  # gravity along -x
            load[i] = -layout.inertias()[i] * d.gravity
        for element in d.elements:
            if isinstance(element, Motor | Brake):
                load[layout.index(element.body, "rotation")] += element.parameters()["torque"]
            elif isinstance(element, GearMesh):
                # delta = u . y - e, e = whirl cos(phase + theta) = whirl cos(theta) at the start
                offset = element.parameters()["whirl"]
                for u, k, _ in element.linear_terms(layout, static=True):
                    load += k * offset * u
        y = np.zeros(layout.n_state)
        y[free] = np.linalg.solve(stiffness[np.ix_(free, free)], load[free])
        return y

    def _solve_in_load_steps(self, guess: np.ndarray, free: np.ndarray) -> np.ndarray:
        """Continuation in the load: the equilibrium at 1/64 of it, then each
        doubling from the last, up to the full load (a heavy load applied at
        once sends the root finder off the mesh's contact)."""
        full = self._params
        y = guess
        try:
            for fraction in (1 / 64, 1 / 16, 1 / 4, 1 / 2, 1.0):
                load = self._config.operating.load_torque * fraction
                operating = dataclasses.replace(self._config.operating, load_torque=load)
                # not validated: a step may lie below the accepted range
                stepped = dataclasses.replace(self._config, operating=operating)
                self._params = self._kernel.parameter_vector(
                    drivetrain.describe(stepped, self._tooth_errors)
                )
                tolerance = STATIC_RESIDUAL * self._static_mesh_force()
                previous = y
                y = self._solve_static(previous, free, "newton")
                if self.static_residual(y) > tolerance:
                    y = self._solve_static(previous, free, "hybr")
                if self.static_residual(y) > tolerance:
                    y = self._solve_static(y, free, "lm")
        finally:
            self._params = full
        return y

    def _static_mesh_force(self) -> float:
        """The studied mesh's static force (N): its pinion's torque over its base radius."""
        return drivetrain.studied_pinion_torque(self._config) / self.geometry.base_radius1

    def _solve_static(self, start: np.ndarray, free: np.ndarray, method: str) -> np.ndarray:
        """Positions at rest from ``start``, the ``free`` ones solved for by
        ``method``: "newton" (:func:`.static_solver.damped_newton`) or one of
        ``scipy.optimize.root``'s ("hybr", "lm")."""
        n_dof = self._description.layout.n_dof
        masses = self._description.inertias()[free]
        y = start.copy()
        y[n_dof:] = 0.0

        def residual(x: np.ndarray) -> np.ndarray:
            y[free] = x * 1e-6  # in micrometres (and microradians): well scaled
            return self._accelerations(y)[free] * masses

        if method == "newton":
            tolerance = STATIC_RESIDUAL * self._static_mesh_force()

            def accepted(x: np.ndarray) -> bool:
                y[free] = x * 1e-6
                return self.static_residual(y) < tolerance

            # the linearised model's d(residual)/dx (every contact closed), for the steps
            # where a bearing's clearance or a mesh's backlash leaves no stiffness at all
            _, stiffness, _ = numerics.linearised_matrices(self._description, static=True)
            reference = -stiffness[np.ix_(free, free)] * 1e-6
            x, _ = damped_newton(residual, start[free] * 1e6, accepted, reference)
            y[free] = x * 1e-6
            return y

        from scipy import optimize  # imported here: only a start Newton missed needs it

        solution = optimize.root(residual, start[free] * 1e6, method=method, tol=1e-12)
        y[free] = solution.x * 1e-6
        return y

    def static_residual(self, y: np.ndarray) -> float:
        """Largest net force (N) on any body of state ``y`` at rest at the start
        (nominal phases 0), torques as forces at the base circles of their
        meshes, the last shaft's torque left out (see above)."""
        d = self._description
        layout = d.layout
        at_rest = y.copy()
        at_rest[layout.n_dof :] = 0.0
        forces = self._accelerations(at_rest) * d.inertias()
        radius: dict[int, float] = {}
        for mesh in d.elements_of(GearMesh):
            radius.setdefault(layout.index(mesh.driver, "rotation"), mesh.base_radius_driver)
            radius.setdefault(layout.index(mesh.driven, "rotation"), mesh.base_radius_driven)
        for i, r in radius.items():
            forces[i] /= r
        forces[self._fixed_rotation()] = 0.0
        return float(np.max(np.abs(forces))) if np.all(np.isfinite(forces)) else math.inf

    def _remove_rigid_rotation(self, y: np.ndarray) -> None:
        """Turn every shaft along the rigid-body rotation (no force changes) so
        that the last shaft's angle is 0 again."""
        layout = self._description.layout
        meshes = self._description.elements_of(GearMesh)
        shift = {meshes[-1].driven: -y[self._fixed_rotation()]}
        for mesh in reversed(meshes):  # r_b1 dtheta_1 + r_b2 dtheta_2 = 0 on each mesh
            shift[mesh.driver] = -mesh.base_radius_driven * shift[mesh.driven] / (
                mesh.base_radius_driver
            )
        for body, delta in shift.items():
            y[layout.index(body, "rotation")] += delta

    def _settle_at_rest(self, start: np.ndarray) -> np.ndarray:
        """Integrate the model at rest (no rotation) until it stops moving.

        The nominal speeds are set to zero, so the meshes and the crack stay
        where they are at angle 0 and the damping brings every body to its
        static position; the neutral rigid-body rotation is then taken out so
        the last shaft's angle is 0 again.
        """
        k = self._kernel
        p = self._params_at_rest()
        p[: k.n_phases] = 0.0
        y = start.copy()
        phases = np.zeros(k.n_phases)
        fir = np.ones((1, 1))
        history = np.zeros((2, k.n_raw))
        history_pos = np.zeros(2, dtype=np.int64)
        steps = 64
        blocks = max(1, round(SETTLING_TIME / (steps * self._time_step)))
        out = np.empty((blocks, k.n_raw))
        bad, _ = k.module.advance(
            y, phases, p, self._table_values, self._ball_cos, self._ball_sin, self._exact,
            self._time_step, steps, 1, blocks, fir, np.zeros(1, dtype=np.int64), history,
            history_pos, out, np.empty((0, 1)),
            SETTLING_BOUND, _CONSTANT, _CONSTANT,
        )  # fmt: skip
        if bad >= 0:
            return start
        self._remove_rigid_rotation(y)
        y[self._description.layout.n_dof :] = 0.0
        return y

    def _check_static_room(self, y: np.ndarray) -> None:
        """Reject a start whose static displacements leave no room for vibration."""
        allowed = numerics.STATIC_FRACTION_OF_BOUND * numerics.DISPLACEMENT_BOUND
        values = self._kernel.module.guard_values(y, self._params)
        name, value = max(values, key=lambda item: abs(item[1]))
        if abs(value) > allowed:
            raise ConfigError(
                f"operating.load_torque = {self._config.operating.load_torque!r} is out of range "
                f"for this gearbox: its static {name} would be {value * 1e3:.3g} mm, allowed "
                f"<= {allowed * 1e3:g} mm (half the divergence guard's "
                f"{numerics.DISPLACEMENT_BOUND * 1e3:g} mm, to leave room for the vibration); "
                f"configuration: {configuration_text(self._config)}"
            )

    # ------------------------------------------------------------ diagnostics

    def cage_angles(self, chunk: SimulationChunk) -> np.ndarray:
        """Cage angle of every bearing (rad, in [0, 2 pi)), ``(n, bearings)``, from a
        chunk simulated with ``record_states=True``."""
        if chunk.phases is None:
            raise ValueError("cage_angles needs a chunk simulated with record_states=True")
        d = self._description
        columns = [d.phase_index(b.cage) for b in d.elements_of(BallBearing)]
        return np.mod(chunk.phases[:, columns], 2.0 * np.pi)

    def ball_loads(self, chunk: SimulationChunk, include_damping: bool = True) -> np.ndarray:
        """Load of every ball (N), shape (n, bearings, balls), from a chunk
        simulated with ``record_states=True``, by the integrator's own law
        (:func:`.elements.ball_bearing.ball_contact_force`).

        ``include_damping=False``: the Hertzian load ``K_b delta^1.5`` alone,
        which is what the paper plots.
        """
        if chunk.states is None or chunk.phases is None:
            raise ValueError("ball_loads needs a chunk simulated with record_states=True")
        cages = self.cage_angles(chunk)
        layout = self._description.layout
        loads = []
        d = self._description
        for k, bearing in enumerate(d.elements_of(BallBearing)):
            relative = bearings.relative_motion(chunk.states, layout, bearing)
            phases = None
            if bearing.models_defects:
                columns = [d.phase_index(name) for name in
                           (bearing.shaft_phase, bearing.spin_phase, bearing.slip_phase)]
                phases = chunk.phases[:, columns]
            loads.append(bearing.loads(relative, cages[:, k], include_damping, phases))
        return np.stack(loads, axis=1)

    def mesh_pair_forces(self, chunk: SimulationChunk) -> np.ndarray:
        """Force carried by each tooth pair of the studied mesh (N), ``(n, pinion
        teeth)``, from a chunk simulated with ``record_states=True``, by the
        mesh's own laws (:meth:`.elements.GearMesh.pair_forces`)."""
        if chunk.states is None or chunk.phases is None:
            raise ValueError("mesh_pair_forces needs a chunk simulated with record_states=True")
        mesh = self._studied_mesh()
        d = self._description
        phase = chunk.phases[:, d.phase_index(mesh.phase)]
        driven_phase = chunk.phases[:, d.phase_index(mesh.driven_phase)]
        speed, _ = self._profile_factors(chunk.first_sample_index, chunk.n_samples)
        # the state of a row is at the end of its sample: the factor at the next boundary
        factor = speed[1:] if speed.size else 1.0
        return mesh.pair_forces(chunk.states, phase, driven_phase, d.layout, factor)

    def _studied_mesh(self) -> GearMesh:
        return [m for m in self._description.elements_of(GearMesh) if m.channels][0]

    # ------------------------------------------------------------ changes

    def update(
        self,
        operating: OperatingPoint | None = None,
        spall: SpallFault | None = None,
        crack: CrackFault | None = None,
        noise_std: float | None = None,
        bearing: BearingDefect | None = None,
    ) -> GearboxConfig:
        """Change the operating point, the faults or the noise from the next chunk on.

        Raises :class:`ConfigError` (and changes nothing) if the result is invalid.
        """
        config = self._config
        fault = config.fault
        changes: dict = {}
        if operating is not None:
            changes["operating"] = operating
        if spall is not None or crack is not None or bearing is not None:
            changes["fault"] = dataclasses.replace(
                fault, spall=spall or fault.spall, crack=crack or fault.crack,
                bearing=bearing or fault.bearing,
            )  # fmt: skip
        if noise_std is not None:
            changes["signal"] = dataclasses.replace(config.signal, noise_std=noise_std)
        new = config.replace(**changes)  # validates
        self._set_config(new)
        return new

    @property
    def tooth_errors(self) -> ToothErrors | None:
        """The studied pair's manufacturing errors given to this simulator (``None``:
        the configuration's own, drawn from ``config.manufacturing`` or ideal)."""
        return self._tooth_errors

    def set_tooth_errors(self, tooth_errors: ToothErrors | None) -> None:
        """Change the studied pair's manufacturing errors from the next chunk on
        (new table values only: the kernel is not recompiled)."""
        previous = self._tooth_errors
        self._tooth_errors = tooth_errors
        try:
            self._set_config(self._config)
        except Exception:
            self._tooth_errors = previous
            self._set_config(self._config)
            raise

    def reconfigure(self, config: GearboxConfig) -> None:
        """Take the operating point, faults and noise of ``config``.

        Anything else that differs (geometry, sampling) cannot change while
        running and raises :class:`ConfigError`.
        """
        fixed_now = dataclasses.replace(
            self._config, operating=config.operating, fault=config.fault,
            signal=dataclasses.replace(self._config.signal, noise_std=config.signal.noise_std),
        )  # fmt: skip
        if fixed_now != config:
            raise ConfigError("only operating, fault and signal.noise_std can change while running")
        self.update(
            config.operating, config.fault.spall, config.fault.crack, config.signal.noise_std,
            config.fault.bearing,
        )

    # ------------------------------------------------------------ running

    def try_configuration(
        self, config: GearboxConfig, n_samples: int,
        profile: OperatingProfile | None | bool = False,
    ) -> None:  # fmt: skip
        """Simulate ``n_samples`` with ``config`` (and ``profile``, if one is given:
        ``None`` for none) from the current state, then put everything back as it
        was; raises :class:`DivergenceError` (or :class:`ConfigError`) if that change
        would make the model diverge."""
        saved, saved_config, saved_profile = self.checkpoint(), self._config, self._profile
        try:
            self.reconfigure(config)
            if profile is not False:
                self._profile = profile  # type: ignore[assignment]
            self._integrate(n_samples, record_states=False)
        finally:
            self._set_config(saved_config)
            self._profile = saved_profile
            self.restore(saved)

    def _integrate(self, n_samples: int, record_states: bool) -> tuple[np.ndarray, np.ndarray]:
        k = self._kernel
        out = np.empty((n_samples, k.n_raw))
        states = np.empty((n_samples if record_states else 0, k.n_state + k.n_phases))
        saved = (self._y.copy(), self._phases.copy(), self._history.copy(),
                 self._history_pos.copy())  # fmt: skip
        speed, load = self._profile_factors(self._sample_index, n_samples)
        with self.kernel_slots:
            bad, refined = k.module.advance(
                self._y, self._phases, self._params, self._table_values,
                self._ball_cos, self._ball_sin, self._exact, self._time_step,
                self._sampling.down, self._sampling.up, n_samples, self._fir,
                self._fir_centre, self._history, self._history_pos, out, states,
                numerics.DISPLACEMENT_BOUND, speed, load,
            )  # fmt: skip
        self.refined_steps += refined
        if bad >= 0:
            reason = self._divergence_reason(self._y)
            # back to the start of this chunk, as if it had not been asked for
            self._y, self._phases, self._history = saved[0], saved[1], saved[2]
            self._history_pos[:] = saved[3]
            index = self._sample_index + bad
            where = (
                f"in the warm-up, {self._warmup:g} s before sample 0" if self._warming_up
                else f"at sample {index} (t = {index / self.sample_rate:.6g} s)"
            )  # fmt: skip
            raise DivergenceError(
                f"the model diverged {where}: {reason}; configuration: "
                f"{configuration_text(self._config)}",
                sample_index=index,
            )
        return out, states

    def _divergence_reason(self, y: np.ndarray) -> str:
        """What the divergence guard saw in the state ``y`` (the kernel's guard_values)."""
        if not np.all(np.isfinite(y)):
            return "the state is not finite"
        values = self._kernel.module.guard_values(y, self._params)
        name, value = max(values, key=lambda item: abs(item[1]))
        return (
            f"{name} {value * 1e3:.4g} mm is beyond the physical bound "
            f"+-{numerics.DISPLACEMENT_BOUND * 1e3:g} mm"
        )

    def advance(self, n_samples: int, record_states: bool = False) -> SimulationChunk:
        """Simulate the next ``n_samples`` output samples."""
        if n_samples < 1:
            raise ValueError(f"n_samples = {n_samples!r} is out of range: allowed >= 1")
        sig = self._config.signal
        k = self._kernel
        out, states = self._integrate(n_samples, record_states)
        n_sensors = len(self._description.sensors)
        accel = out[:, :n_sensors].copy()
        if sig.noise_std > 0.0:
            accel += self._rng.normal(0.0, sig.noise_std, size=accel.shape)
        angle = np.mod(np.arctan2(out[:, k.n_raw - 1], out[:, k.n_raw - 2]), 2.0 * np.pi)
        previous = np.concatenate(([self._tacho_previous_angle], angle[:-1]))
        tacho = (angle < previous).astype(np.float64)  # wrapped past 2 pi
        self._tacho_previous_angle = float(angle[-1])
        mesh = self._studied_mesh().name
        chunk = SimulationChunk(
            first_sample_index=self._sample_index,
            sample_rate=sig.sample_rate,
            accel=accel,
            mesh_force=out[:, k.channel(f"{mesh}.force")].copy(),
            mesh_stiffness=out[:, k.channel(f"{mesh}.stiffness")].copy(),
            transmission_error=out[:, k.channel(f"{mesh}.transmission_error")].copy(),
            pinion_angle=angle,
            tacho=tacho,
            states=states[:, : k.n_state] if record_states else None,
            phases=states[:, k.n_state :] if record_states else None,
        )
        self._sample_index += n_samples
        return chunk

    def run(self, duration: float, chunk_samples: int = 51200, **kwargs) -> SimulationChunk:
        """Simulate ``duration`` seconds from now in one :class:`SimulationChunk`."""
        n_total = max(1, round(duration * self.sample_rate))
        pieces = []
        while n_total > 0:
            n = min(chunk_samples, n_total)
            pieces.append(self.advance(n, **kwargs))
            n_total -= n
        return concatenate_chunks(pieces)


def fault_response(
    sim: GearboxSimulator,
    duration: float,
    spall: SpallFault | None = None,
    crack: CrackFault | None = None,
) -> tuple[SimulationChunk, SimulationChunk]:
    """The same state run ``duration`` s without, then with the fault: (healthy, faulty).

    Their difference is what the fault alone does (the "fault response"). The
    simulator is left after the faulty run, with the fault in effect.
    """
    start = sim.checkpoint()
    healthy = sim.run(duration)
    sim.restore(start)
    sim.update(spall=spall, crack=crack)
    faulty = sim.run(duration)
    return healthy, faulty

def concatenate_chunks(chunks: list[SimulationChunk]) -> SimulationChunk:
    """Join consecutive chunks into one."""
    first = chunks[0]

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(c, name) for c in chunks])

    states = None if first.states is None else cat("states")
    phases = None if first.phases is None else cat("phases")
    return SimulationChunk(
        first_sample_index=first.first_sample_index,
        sample_rate=first.sample_rate,
        accel=cat("accel"),
        mesh_force=cat("mesh_force"),
        mesh_stiffness=cat("mesh_stiffness"),
        transmission_error=cat("transmission_error"),
        pinion_angle=cat("pinion_angle"),
        tacho=cat("tacho"),
        states=states,
        phases=phases,
    )
