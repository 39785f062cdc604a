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

Output sampling: the model is integrated with the step its stiffest mode
allows (:func:`.numerics.choose_time_step`: a whole number
``steps_per_sample`` of steps per output sample, whatever the sample rate)
and decimated by a linear-phase FIR (Kaiser window, pass band to
0.4 fs, at least ``FIR_STOPBAND_DB`` down from 0.6 fs, so nothing that folds
into the pass band survives). Every channel goes through the same filter, so
all channels share one fixed delay of ``filter_delay`` seconds, like the
anti-alias filter of a real acquisition system.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from . import bearings, numerics
from . import dynamics as dyn
from .config import ConfigError, CrackFault, GearboxConfig, OperatingPoint, SpallFault, validate
from .geometry import GearPairGeometry, characteristic_frequencies
from .shaft import CrackStiffness
from .stiffness import MeshStiffness

ACCEL_CHANNELS = ("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y")
MESH_CHANNELS = ("mesh_force", "mesh_stiffness", "transmission_error")
MESH_UNITS = ("N", "N/m", "m")
FIR_STOPBAND_DB = 80.0
#: motor speed-torque slope: brings the rigid-body rotation to rest in about
#: this time constant (s); any stiff speed-controlled drive would do
SPEED_TIME_CONSTANT = 0.05
#: the relative displacements the divergence guard bounds, besides the
#: transmission error (the same pairs as in dynamics.advance)
GUARDED_DEFLECTIONS = {
    "shaft 1 deflection x": (0, 6),
    "shaft 1 deflection y": (1, 7),
    "shaft 2 deflection x": (3, 12),
    "shaft 2 deflection y": (4, 13),
    "bearing 1 deflection x": (6, 8),
    "bearing 1 deflection y": (7, 9),
    "bearing 2 deflection x": (12, 14),
    "bearing 2 deflection y": (13, 15),
}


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


def configuration_text(config: GearboxConfig) -> str:
    """The live part of a configuration in one line, for error messages."""
    op = config.operating
    sp = config.fault.spall
    cr = config.fault.crack
    parts = [f"speed {op.speed_rpm:g} rpm", f"load {op.load_torque:g} N m"]
    if sp.active:
        parts.append(
            f"spall {sp.length * 1e3:g} x {sp.width * 1e3:g} x {sp.depth * 1e3:g} mm at "
            f"{sp.position * 1e3:g} mm on tooth {sp.tooth}"
        )
    if cr.active:
        parts.append(f"crack {cr.angle_deg:g} deg (initial angle {cr.initial_angle_deg:g} deg)")
    if not sp.active and not cr.active:
        parts.append("healthy")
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
    states: np.ndarray | None = None  # (n, 36) positions then velocities (unfiltered)
    phases: np.ndarray | None = None  # (n, 3) nominal pinion and cage angles with states (rad)

    @property
    def n_samples(self) -> int:
        return int(self.accel.shape[0])

    @property
    def start_time(self) -> float:
        """Time of the first sample since the start of the run (s)."""
        return self.first_sample_index / self.sample_rate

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


def design_decimation_filter(steps_per_sample: int) -> np.ndarray:
    """Linear-phase low-pass FIR for decimating by ``steps_per_sample``.

    Pass band to 0.4 of the output rate, stop band from 0.6 of it with at least
    :data:`FIR_STOPBAND_DB` attenuation (scipy's Kaiser-window design); odd
    length so its delay is a whole number of integrator steps.
    """
    if steps_per_sample == 1:
        return np.ones(1)
    nyquist_internal = 0.5 * steps_per_sample  # in units of the output rate
    width = 0.2 / nyquist_internal
    # Kaiser's formulas land ~1 dB short of the asked attenuation: ask 3 dB more
    n_taps, beta = signal.kaiserord(FIR_STOPBAND_DB + 3.0, width)
    n_taps |= 1
    return signal.firwin(n_taps, 0.5 / nyquist_internal, window=("kaiser", beta))


def _cage_offsets(balls: int) -> tuple[np.ndarray, np.ndarray]:
    angles = 2.0 * np.pi * np.arange(balls) / balls
    return np.cos(angles), np.sin(angles)


class GearboxSimulator:
    """The 18-DOF gearbox advanced in chunks of output samples.

    Parameters
    ----------
    config : the model configuration (validated again here).
    warmup : model time (s) simulated and discarded before sample 0, so the
        run starts in steady state (static equilibrium, then settling).
    """

    def __init__(self, config: GearboxConfig, warmup: float = 0.1) -> None:
        validate(config)
        self._initial_config = config
        self._warmup = warmup
        self.geometry = GearPairGeometry.from_config(config.gears)
        self._stiffness_model = MeshStiffness.from_config(config)
        healthy = self._stiffness_model.table(None)
        self.healthy_mean_stiffness = float(healthy.mean)
        self._time_step, self._steps_per_sample = numerics.choose_time_step(
            config, float(np.max(healthy.stiffness)), self._mesh_damping(config)
        )
        self._fir = design_decimation_filter(self._steps_per_sample)
        self._cos_off, self._sin_off = _cage_offsets(config.bearing.balls)
        self.reset()

    # ------------------------------------------------------------ properties

    @property
    def config(self) -> GearboxConfig:
        return self._config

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
        """Integrator step (s), chosen by :func:`.numerics.choose_time_step`."""
        return self._time_step

    @property
    def steps_per_sample(self) -> int:
        """Integrator steps per output sample (the decimation ratio)."""
        return self._steps_per_sample

    @property
    def filter_delay(self) -> float:
        """Delay of the anti-alias filter, the same on every channel (s)."""
        return (len(self._fir) - 1) / 2 * self._time_step

    @property
    def stiffness_table(self):
        """The mesh stiffness table in use (see :mod:`.stiffness`)."""
        return self._table

    def characteristic_frequencies(self) -> dict[str, float]:
        return characteristic_frequencies(self._config)

    # ------------------------------------------------------------ set-up

    def reset(self) -> None:
        """Back to the configuration given at construction, sample 0, steady state."""
        self._config = self._initial_config
        self._table = self._stiffness_model.table(self._config.fault.spall)
        self._params = self._parameters(self._config)
        self._table_values = np.ascontiguousarray(self._table.stiffness, dtype=np.float64)
        self._rng = np.random.default_rng(self._config.signal.seed)
        self._phases = np.zeros(dyn.N_PHASES)
        self._y = self._static_equilibrium()
        self._static_state = self._y.copy()
        n_taps = len(self._fir)
        self._history = np.zeros((2 * n_taps, dyn.N_RAW))
        self._history_pos = np.zeros(1, dtype=np.int64)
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

    def _mesh_damping(self, config: GearboxConfig) -> float:
        """Mesh damping coefficient (N s/m) from the damping ratio of the mesh mode."""
        g = config.gears
        rb1, rb2 = self.geometry.base_radius1, self.geometry.base_radius2
        j1, j2 = g.pinion.inertia, g.gear.inertia
        m_equiv = j1 * j2 / (j1 * rb2**2 + j2 * rb1**2)
        return 2.0 * g.mesh_damping_ratio * math.sqrt(self.healthy_mean_stiffness * m_equiv)

    def _parameters(self, config: GearboxConfig) -> np.ndarray:
        g = config.gears
        geo = self.geometry
        rb1, rb2 = geo.base_radius1, geo.base_radius2
        crack = CrackStiffness.from_config(config, rb1)
        omega1 = config.operating.pinion_speed
        t1 = config.operating.load_torque
        j1, j2 = g.pinion.inertia, g.gear.inertia
        j_rigid = j1 + j2 * (rb1 / rb2) ** 2  # rigid-body rotation seen at the pinion
        br = config.bearing
        sup = config.support
        p = np.zeros(dyn.N_PARAMS)
        p[dyn.P_INV_MASS :] = 1.0 / self._inertias(config)
        p[dyn.P_RB1] = rb1
        p[dyn.P_RB2] = rb2
        p[dyn.P_COS_ALPHA] = math.cos(g.pressure_angle)
        p[dyn.P_SIN_ALPHA] = math.sin(g.pressure_angle)
        p[dyn.P_MESH_DAMPING] = self._mesh_damping(config)
        p[dyn.P_T1] = t1
        p[dyn.P_T2] = t1 * rb2 / rb1  # = T1 z2/z1 (paper eqs 13-18)
        p[dyn.P_SPEED_SLOPE] = j_rigid / SPEED_TIME_CONSTANT
        p[dyn.P_OMEGA1] = omega1
        p[dyn.P_OMEGA2] = omega1 * g.pinion.teeth / g.gear.teeth
        p[dyn.P_K_SHAFT1] = crack.shaft_stiffness
        p[dyn.P_K_SHAFT2] = crack.shaft_stiffness
        p[dyn.P_C_SHAFT] = config.shaft.damping
        p[dyn.P_DK_X] = crack.delta_kx
        p[dyn.P_DK_Y] = crack.delta_ky
        p[dyn.P_COS_THETA] = math.cos(crack.initial_angle)
        p[dyn.P_SIN_THETA] = math.sin(crack.initial_angle)
        p[dyn.P_WHIRL] = crack.whirl_amplitude
        p[dyn.P_K_BALL] = br.contact_stiffness
        p[dyn.P_C_BALL] = br.contact_damping
        p[dyn.P_CLEARANCE] = br.radial_clearance
        ratio = br.ball_diameter / br.pitch_diameter * math.cos(math.radians(br.contact_angle_deg))
        p[dyn.P_CAGE_RATIO] = 0.5 * (1.0 - ratio)
        p[dyn.P_K_HOUSING] = sup.housing_stiffness
        p[dyn.P_C_HOUSING] = sup.housing_damping
        p[dyn.P_K_SENSOR] = sup.resonator_stiffness
        p[dyn.P_C_SENSOR] = sup.resonator_damping
        return p

    @property
    def state(self) -> np.ndarray:
        """Copy of the state now: 18 positions then 18 velocities (see dynamics)."""
        return self._y.copy()

    def derivative(self, y: np.ndarray, elapsed: float = 0.0) -> np.ndarray:
        """Time derivative of state ``y`` at ``elapsed`` seconds from now.

        The nominal phases advance at the current speeds; this is the
        right-hand side the integrator uses, for reference solvers and checks.
        """
        p = self._params
        omega = np.array(
            [p[dyn.P_OMEGA1], p[dyn.P_OMEGA1] * p[dyn.P_CAGE_RATIO],
             p[dyn.P_OMEGA2] * p[dyn.P_CAGE_RATIO]]
        )  # fmt: skip
        return self._derivative_at(y, self._phases[:3] + omega * elapsed)

    def _derivative_at(self, y: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """Time derivative of ``y`` at the nominal ``phases`` (pinion, cages; rad)."""
        p = self._params
        trig = np.column_stack((np.cos(phases), np.sin(phases))).ravel()
        dydt = np.empty(dyn.N_STATE)
        scratch = np.empty(dyn.N_RAW)
        dyn.rhs(
            np.ascontiguousarray(y, dtype=np.float64), phases[0], trig, p, self._table_values,
            self._cos_off, self._sin_off, dydt, scratch,
        )  # fmt: skip
        return dydt

    def _accelerations(self, y: np.ndarray) -> np.ndarray:
        """Accelerations at rest at the start (every nominal phase 0, as the
        static equilibrium and the run's start take them)."""
        return self._derivative_at(y, np.zeros(3))[dyn.N_DOF :]

    def _static_equilibrium(self) -> np.ndarray:
        """Positions where every force balances at rest (gear angle held at 0).

        The rigid-body rotation is neutral, so the gear angle is fixed and the
        gear's torque balance, which repeats the pinion's, is dropped. Solved
        by Powell's hybrid method, then Levenberg-Marquardt if that does not
        converge (the bearings' clearance and the tabulated mesh stiffness make
        the residual only piecewise smooth, and hybr stalls at some crack
        angles); if neither does, a damped settling run at rest from the best
        guess, polished by the root finder. A start whose residual force is
        not below :data:`STATIC_RESIDUAL` of the static mesh force raises
        :class:`StaticEquilibriumError`, and one whose static transmission
        error or deflections leave no room for vibration inside the divergence
        guard's bound raises :class:`ConfigError`.
        """
        free = np.array([i for i in range(dyn.N_DOF) if i != 5])
        guess = np.zeros(dyn.N_STATE)
        # start from the mesh deflection under the nominal load
        guess[2] = self._params[dyn.P_T1] / self.geometry.base_radius1 / self._table_values[0]
        guess[2] /= self.geometry.base_radius1
        tolerance = STATIC_RESIDUAL * self._static_mesh_force()
        best = guess
        linear = self._linear_static_guess(free)
        attempts = (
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
        """Static deflections of the linearised model (see :mod:`.numerics`): the
        mesh at its stiffness at angle 0, the cracked shaft as it is there, gravity,
        the load torque and the whirl offset; a start inside the mesh's contact."""
        p = self._params
        k_mesh = float(self._table_values[0])
        _, stiffness, _ = numerics.linearised_matrices(self._config, k_mesh, 0.0)
        breathing = 0.5 * (1.0 + p[dyn.P_COS_THETA])  # at nominal angle 0
        for axis, delta_k in ((0, p[dyn.P_DK_X]), (1, p[dyn.P_DK_Y])):
            reduction = breathing * delta_k  # shaft 1: gear body (0, 1) to race (6, 7)
            gear, race = axis, 6 + axis
            stiffness[gear, gear] -= reduction
            stiffness[race, race] -= reduction
            stiffness[gear, race] += reduction
            stiffness[race, gear] += reduction
        masses = self._inertias(self._config)
        load = np.zeros(dyn.N_DOF)
        for i in (0, 3, 6, 8, 10, 12, 14, 16):  # gravity along -x (see dynamics)
            load[i] = -masses[i] * dyn.GRAVITY
        load[2] = p[dyn.P_T1]
        direction = np.zeros(dyn.N_DOF)
        direction[:6] = (-p[dyn.P_COS_ALPHA], p[dyn.P_SIN_ALPHA], p[dyn.P_RB1],
                         p[dyn.P_COS_ALPHA], -p[dyn.P_SIN_ALPHA], p[dyn.P_RB2])  # fmt: skip
        load += k_mesh * p[dyn.P_WHIRL] * direction  # delta = direction . y - e_w, e_w(0) = R_w
        y = np.zeros(dyn.N_STATE)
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
                self._params = self._parameters(
                    dataclasses.replace(self._config, operating=operating)
                )
                y = self._solve_static(y, free, "hybr")
                if self.static_residual(y) > STATIC_RESIDUAL * self._static_mesh_force():
                    y = self._solve_static(y, free, "lm")
        finally:
            self._params = full
        return y

    def _static_mesh_force(self) -> float:
        return self._params[dyn.P_T1] / self.geometry.base_radius1

    def _solve_static(self, start: np.ndarray, free: np.ndarray, method: str) -> np.ndarray:
        masses = self._inertias(self._config)[free]
        y = start.copy()
        y[dyn.N_DOF :] = 0.0

        def residual(x: np.ndarray) -> np.ndarray:
            y[free] = x * 1e-6  # in micrometres (and microradians): well scaled
            return self._accelerations(y)[free] * masses

        solution = optimize.root(residual, start[free] * 1e6, method=method, tol=1e-12)
        y[free] = solution.x * 1e-6
        return y

    def static_residual(self, y: np.ndarray) -> float:
        """Largest net force (N) on any body of state ``y`` at rest at the start
        (nominal phases 0), torques as forces at the base circles, the gear's
        torque left out (see above)."""
        at_rest = y.copy()
        at_rest[dyn.N_DOF :] = 0.0
        forces = self._accelerations(at_rest) * self._inertias(self._config)
        forces[2] /= self.geometry.base_radius1
        forces[5] = 0.0
        return float(np.max(np.abs(forces))) if np.all(np.isfinite(forces)) else math.inf

    def _settle_at_rest(self, start: np.ndarray) -> np.ndarray:
        """Integrate the model at rest (no rotation) until it stops moving.

        The nominal speeds are set to zero, so the mesh and the crack stay where
        they are at angle 0 and the damping brings every body to its static
        position; the neutral rigid-body rotation is then taken out so the
        gear angle is 0 again.
        """
        p = self._params.copy()
        p[dyn.P_OMEGA1] = 0.0
        p[dyn.P_OMEGA2] = 0.0
        y = start.copy()
        phases = np.zeros(dyn.N_PHASES)
        fir = np.ones(1)
        history = np.zeros((2, dyn.N_RAW))
        history_pos = np.zeros(1, dtype=np.int64)
        steps = 64
        blocks = max(1, round(SETTLING_TIME / (steps * self._time_step)))
        out = np.empty((blocks, dyn.N_RAW))
        bad = dyn.advance(
            y, phases, p, self._table_values, self._cos_off, self._sin_off,
            self._time_step, steps, blocks, fir, history, history_pos, out, np.empty((0, 1)),
            SETTLING_BOUND,
        )  # fmt: skip
        if bad >= 0:
            return start
        rb1, rb2 = self.geometry.base_radius1, self.geometry.base_radius2
        y[2] += y[5] * rb2 / rb1  # along the rigid-body rotation: no force changes
        y[5] = 0.0
        y[dyn.N_DOF :] = 0.0
        return y

    def _check_static_room(self, y: np.ndarray) -> None:
        """Reject a start whose static displacements leave no room for vibration."""
        allowed = numerics.STATIC_FRACTION_OF_BOUND * numerics.DISPLACEMENT_BOUND
        p = self._params
        te = (
            (y[3] - y[0]) * p[dyn.P_COS_ALPHA] + (y[1] - y[4]) * p[dyn.P_SIN_ALPHA]
            + p[dyn.P_RB1] * y[2] + p[dyn.P_RB2] * y[5]
        )  # fmt: skip
        quantities = {"transmission error": te}
        for name, (a, b) in GUARDED_DEFLECTIONS.items():
            quantities[name] = y[a] - y[b]
        name, value = max(quantities.items(), key=lambda item: abs(item[1]))
        if abs(value) > allowed:
            raise ConfigError(
                f"operating.load_torque = {self._config.operating.load_torque!r} is out of range "
                f"for this gearbox: its static {name} would be {value * 1e3:.3g} mm, allowed "
                f"<= {allowed * 1e3:g} mm (half the divergence guard's "
                f"{numerics.DISPLACEMENT_BOUND * 1e3:g} mm, to leave room for the vibration); "
                f"configuration: {configuration_text(self._config)}"
            )

    @staticmethod
    def _inertias(config: GearboxConfig) -> np.ndarray:
        """Mass or moment of inertia of each degree of freedom, in DOF order."""
        return numerics.dof_inertias(config)

    def ball_loads(self, chunk: SimulationChunk, include_damping: bool = True) -> np.ndarray:
        """Load of every ball (N), shape (n, 2 bearings, balls), from a chunk
        simulated with ``record_states=True`` (see :mod:`.bearings`)."""
        if chunk.states is None or chunk.phases is None:
            raise ValueError("ball_loads needs a chunk simulated with record_states=True")
        return np.stack(
            [
                bearings.ball_loads(
                    chunk.states,
                    self._config.bearing,
                    chunk.phases[:, phase],
                    which,
                    include_damping,
                )  # fmt: skip
                for which, (_, _, phase) in bearings.BEARING_NODES.items()
            ],
            axis=1,
        )

    # ------------------------------------------------------------ changes

    def update(
        self,
        operating: OperatingPoint | None = None,
        spall: SpallFault | None = None,
        crack: CrackFault | None = None,
        noise_std: float | None = None,
    ) -> GearboxConfig:
        """Change the operating point, the faults or the noise from the next chunk on.

        Raises :class:`ConfigError` (and changes nothing) if the result is invalid.
        """
        config = self._config
        fault = config.fault
        changes: dict = {}
        if operating is not None:
            changes["operating"] = operating
        if spall is not None or crack is not None:
            changes["fault"] = dataclasses.replace(
                fault, spall=spall or fault.spall, crack=crack or fault.crack
            )
        if noise_std is not None:
            changes["signal"] = dataclasses.replace(config.signal, noise_std=noise_std)
        new = config.replace(**changes)  # validates
        if new.fault.spall != config.fault.spall:
            table = self._stiffness_model.table(new.fault.spall)
            self._table = table
            self._table_values = np.ascontiguousarray(table.stiffness, dtype=np.float64)
        self._params = self._parameters(new)
        self._config = new
        return new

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
            config.operating, config.fault.spall, config.fault.crack, config.signal.noise_std
        )

    def try_configuration(self, config: GearboxConfig, n_samples: int) -> None:
        """Simulate ``n_samples`` with ``config`` from the current state, then put
        everything back as it was; raises :class:`DivergenceError` (or
        :class:`ConfigError`) if that change would make the model diverge."""
        saved = (
            self._config, self._params, self._table, self._table_values, self._y.copy(),
            self._phases.copy(), self._history.copy(), self._history_pos.copy(),
        )  # fmt: skip
        try:
            self.reconfigure(config)
            self._integrate(n_samples, record_states=False)
        finally:
            (self._config, self._params, self._table, self._table_values, self._y,
             self._phases, self._history, self._history_pos) = saved  # fmt: skip

    # ------------------------------------------------------------ running

    def _integrate(self, n_samples: int, record_states: bool) -> tuple[np.ndarray, np.ndarray]:
        out = np.empty((n_samples, dyn.N_RAW))
        states = np.empty((n_samples if record_states else 0, dyn.N_STATE + dyn.N_PHASES))
        saved = (self._y.copy(), self._phases.copy(), self._history.copy(), self._history_pos[0])
        bad = dyn.advance(
            self._y, self._phases, self._params, self._table_values,
            self._cos_off, self._sin_off, self._time_step, self._steps_per_sample, n_samples,
            self._fir, self._history, self._history_pos, out, states, numerics.DISPLACEMENT_BOUND,
        )  # fmt: skip
        if bad >= 0:
            reason = self._divergence_reason(self._y)
            # back to the start of this chunk, as if it had not been asked for
            self._y, self._phases, self._history = saved[0], saved[1], saved[2]
            self._history_pos[0] = saved[3]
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
        """What the divergence guard saw in the state ``y`` (see dynamics.advance)."""
        if not np.all(np.isfinite(y)):
            return "the state is not finite"
        p = self._params
        te = (
            (y[3] - y[0]) * p[dyn.P_COS_ALPHA] + (y[1] - y[4]) * p[dyn.P_SIN_ALPHA]
            + p[dyn.P_RB1] * y[2] + p[dyn.P_RB2] * y[5]
            - p[dyn.P_WHIRL] * math.cos(self._phases[dyn.PH_PINION])
        )  # fmt: skip
        quantities = {"transmission error": te}
        for name, (a, b) in GUARDED_DEFLECTIONS.items():
            quantities[name] = y[a] - y[b]
        name, value = max(quantities.items(), key=lambda item: abs(item[1]))
        return (
            f"{name} {value * 1e3:.4g} mm is beyond the physical bound "
            f"+-{numerics.DISPLACEMENT_BOUND * 1e3:g} mm"
        )

    def advance(self, n_samples: int, record_states: bool = False) -> SimulationChunk:
        """Simulate the next ``n_samples`` output samples."""
        if n_samples < 1:
            raise ValueError(f"n_samples = {n_samples!r} is out of range: allowed >= 1")
        sig = self._config.signal
        out, states = self._integrate(n_samples, record_states)
        accel = out[:, : dyn.C_ACC_2Y + 1].copy()
        if sig.noise_std > 0.0:
            accel += self._rng.normal(0.0, sig.noise_std, size=accel.shape)
        angle = np.mod(np.arctan2(out[:, dyn.C_ANGLE_SIN], out[:, dyn.C_ANGLE_COS]), 2.0 * np.pi)
        previous = np.concatenate(([self._tacho_previous_angle], angle[:-1]))
        tacho = (angle < previous).astype(np.float64)  # wrapped past 2 pi
        self._tacho_previous_angle = float(angle[-1])
        chunk = SimulationChunk(
            first_sample_index=self._sample_index,
            sample_rate=sig.sample_rate,
            accel=accel,
            mesh_force=out[:, dyn.C_MESH_FORCE].copy(),
            mesh_stiffness=out[:, dyn.C_MESH_STIFFNESS].copy(),
            transmission_error=out[:, dyn.C_TE].copy(),
            pinion_angle=angle,
            tacho=tacho,
            states=states[:, : dyn.N_STATE] if record_states else None,
            phases=states[:, dyn.N_STATE :] if record_states else None,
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
