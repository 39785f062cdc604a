# Frozen copy of gearbox_sim_ros/model/dynamics.py at d41b326, before issue 8 (no
# divergence guard): the "before" of benchmarks/before_after.py. Do not edit.
"""The 18-degree-of-freedom equations of motion and the compiled RK4 stepper.

Degrees of freedom (paper assumption 1; X vertical, gravity along -X):

====  =====================================  ====  ==============================
 idx  coordinate                              idx  coordinate
====  =====================================  ====  ==============================
  0   pinion x                                 9   housing 1 y
  1   pinion y                                10   sensor 1 x
  2   pinion angle minus nominal (rad)        11   sensor 1 y
  3   gear x                                  12   inner race 2 x
  4   gear y                                  13   inner race 2 y
  5   gear angle minus nominal (rad)          14   housing 2 x
  6   inner race 1 x                          15   housing 2 y
  7   inner race 1 y                          16   sensor 2 x
  8   housing 1 x                             17   sensor 2 y
====  =====================================  ====  ==============================

The gear angle is counted in the pinion's sense of rotation, so the nominal
kinematics ``r_b1 theta_1 + r_b2 theta_2 = 0`` hold exactly and the rotation
enters the transmission error only through the deviations (paper eq 47).

Every element is one force between two nodes applied with opposite signs to
both (or between a node and the ground), so Newton's third law holds by
construction; see physics.md section 6 for the slips in the printed equations
that this avoids. Mesh force: ``F_m = max(0, k_m delta + c_m d(delta)/dt)`` while
``delta > 0`` (no tension, no back-flank contact). Driving torque: the nominal
torque minus a motor speed-torque slope on the pinion speed deviation, the
only thing that holds the otherwise neutral rigid-body rotation at its speed.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

N_DOF = 18
N_STATE = 2 * N_DOF
GRAVITY = 9.81  # m/s^2

# indices into the parameter vector handed to the compiled code
(
    P_RB1,
    P_RB2,
    P_COS_ALPHA,
    P_SIN_ALPHA,
    P_MESH_DAMPING,
    P_T1,
    P_T2,
    P_SPEED_SLOPE,
    P_OMEGA1,
    P_OMEGA2,
    P_K_SHAFT1,
    P_K_SHAFT2,
    P_C_SHAFT,
    P_DK_X,
    P_DK_Y,
    P_COS_THETA,
    P_SIN_THETA,
    P_WHIRL,
    P_K_BALL,
    P_C_BALL,
    P_CLEARANCE,
    P_CAGE_RATIO,
    P_K_HOUSING,
    P_C_HOUSING,
    P_K_SENSOR,
    P_C_SENSOR,
    P_INV_MASS,  # followed by N_DOF inverse masses / inertias, in DOF order
) = range(27)
N_PARAMS = P_INV_MASS + N_DOF

# channels produced at the internal rate, before the anti-alias filter
(
    C_ACC_1X,
    C_ACC_1Y,
    C_ACC_2X,
    C_ACC_2Y,
    C_MESH_FORCE,
    C_MESH_STIFFNESS,
    C_TE,
    C_ANGLE_COS,
    C_ANGLE_SIN,
    N_RAW,
) = range(10)

# nominal phases carried between steps: pinion angle, cage angles of both bearings
(PH_PINION, PH_CAGE1, PH_CAGE2, N_PHASES) = range(4)

TWO_PI = 2.0 * math.pi


# ``error_model="numpy"`` everywhere: nothing here divides by a run-time value
# that could be zero, so the Python error model's zero checks are pure overhead.
# Everything :func:`advance` calls is ``inline="always"`` (inlined by numba, not
# left to LLVM): see :func:`advance` for why that matters.


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _table_lookup(table: np.ndarray, angle: float) -> float:
    """Linear interpolation in a table over [0, 2 pi), periodic."""
    n = table.shape[0]
    turns = angle * (1.0 / TWO_PI)
    pos = (turns - math.floor(turns)) * n  # floor is much cheaper than fmod here
    i = int(pos)
    frac = pos - i
    if i >= n:
        i = 0
        frac = 0.0
    j = i + 1
    if j == n:
        j = 0
    return table[i] + frac * (table[j] - table[i])


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _bearing(
    p: np.ndarray, y: np.ndarray, race: int, housing: int, cos_cage: float, sin_cage: float,
    cos_off: np.ndarray, sin_off: np.ndarray,
) -> tuple[float, float]:  # fmt: skip
    """Hertzian ball forces of one bearing on its inner race (x, y); the housing
    takes the opposite."""
    k_ball = p[P_K_BALL]
    c_ball = p[P_C_BALL]
    clearance = p[P_CLEARANCE]
    dx = y[race] - y[housing]
    dy = y[race + 1] - y[housing + 1]
    dvx = y[N_DOF + race] - y[N_DOF + housing]
    dvy = y[N_DOF + race + 1] - y[N_DOF + housing + 1]
    fx = 0.0
    fy = 0.0
    # branch-free so the loop over balls vectorises: a ball off its race gives 0
    for i in range(cos_off.shape[0]):
        c = cos_cage * cos_off[i] - sin_cage * sin_off[i]
        s = sin_cage * cos_off[i] + cos_cage * sin_off[i]
        delta = max(dx * c + dy * s - clearance, 0.0)
        touching = 1.0 if delta > 0.0 else 0.0
        force = max(
            k_ball * delta * math.sqrt(delta) + touching * c_ball * (dvx * c + dvy * s), 0.0
        )
        fx += force * c
        fy += force * s
    return -fx, -fy


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _spring(y: np.ndarray, a: int, b: int, k: float, c: float) -> float:
    """Force of a linear spring-damper on coordinate b (a gets the opposite)."""
    return k * (y[a] - y[b]) + c * (y[N_DOF + a] - y[N_DOF + b])


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _rhs(
    y: np.ndarray,
    phi: float,
    trig: np.ndarray,
    p: np.ndarray,
    table: np.ndarray,
    cos_off: np.ndarray,
    sin_off: np.ndarray,
    dydt: np.ndarray,
    out: np.ndarray,
    want_out: bool,
) -> None:
    """Time derivative of the state ``y`` (positions, then velocities).

    ``phi`` is the nominal pinion angle and ``trig`` holds the cosine and sine
    of the nominal phases (pinion, cage 1, cage 2), so no trigonometric function
    is evaluated here. ``dydt`` receives velocities, then accelerations.
    ``out`` receives the channels of this instant (sensor accelerations, mesh
    force, stiffness, transmission error), only if ``want_out``.

    Every force is kept in a local variable and each acceleration is written
    once at the end: accumulating into ``dydt`` in place made the compiler
    store and reload it after every term, since it cannot rule out that
    ``dydt`` shares memory with ``y`` or ``p``.
    """
    n = N_DOF
    ca = p[P_COS_ALPHA]
    sa = p[P_SIN_ALPHA]
    rb1 = p[P_RB1]
    rb2 = p[P_RB2]
    cos_phi = trig[0]
    sin_phi = trig[1]

    # --- gear mesh (paper eqs 19, 47, 49), whirl e_w = R_w cos(omega_1 t)
    whirl = p[P_WHIRL]
    e_w = whirl * cos_phi
    de_w = -whirl * p[P_OMEGA1] * sin_phi
    delta = (y[3] - y[0]) * ca + (y[1] - y[4]) * sa + rb1 * y[2] + rb2 * y[5] - e_w
    ddelta = (
        (y[n + 3] - y[n]) * ca + (y[n + 1] - y[n + 4]) * sa
        + rb1 * y[n + 2] + rb2 * y[n + 5] - de_w
    )  # fmt: skip
    k_mesh = _table_lookup(table, phi + y[2])
    f_mesh = 0.0
    if delta > 0.0:
        f_mesh = k_mesh * delta + p[P_MESH_DAMPING] * ddelta
        if f_mesh < 0.0:
            f_mesh = 0.0

    # --- shafts: gear body to inner race; shaft 1 breathes (paper eqs 38-42):
    # f = [1 - cos(phi + theta + pi)]/2 = [1 + cos(phi + theta)]/2
    cos_shifted = cos_phi * p[P_COS_THETA] - sin_phi * p[P_SIN_THETA]
    breathing = 0.5 * (1.0 + cos_shifted)
    cs = p[P_C_SHAFT]
    shaft_1x = _spring(y, 0, 6, p[P_K_SHAFT1] - breathing * p[P_DK_X], cs)
    shaft_1y = _spring(y, 1, 7, p[P_K_SHAFT1] - breathing * p[P_DK_Y], cs)
    shaft_2x = _spring(y, 3, 12, p[P_K_SHAFT2], cs)
    shaft_2y = _spring(y, 4, 13, p[P_K_SHAFT2], cs)

    # --- bearings: inner race to housing, Hertzian balls with clearance
    ball_1x, ball_1y = _bearing(p, y, 6, 8, trig[2], trig[3], cos_off, sin_off)
    ball_2x, ball_2y = _bearing(p, y, 12, 14, trig[4], trig[5], cos_off, sin_off)

    # --- housings to ground, sensor resonators on the housings
    kh = p[P_K_HOUSING]
    ch = p[P_C_HOUSING]
    kr = p[P_K_SENSOR]
    cr = p[P_C_SENSOR]
    sensor_1x = _spring(y, 10, 8, kr, cr)
    sensor_1y = _spring(y, 11, 9, kr, cr)
    sensor_2x = _spring(y, 16, 14, kr, cr)
    sensor_2y = _spring(y, 17, 15, kr, cr)

    # --- net force on each coordinate: every element above with opposite
    # signs on its two nodes
    f0 = f_mesh * ca - shaft_1x
    f1 = -f_mesh * sa - shaft_1y
    f2 = p[P_T1] - p[P_SPEED_SLOPE] * y[n + 2] - f_mesh * rb1
    f3 = -f_mesh * ca - shaft_2x
    f4 = f_mesh * sa - shaft_2y
    f5 = p[P_T2] - f_mesh * rb2
    f6 = shaft_1x + ball_1x
    f7 = shaft_1y + ball_1y
    f8 = -ball_1x - (kh * y[8] + ch * y[n + 8]) + sensor_1x
    f9 = -ball_1y - (kh * y[9] + ch * y[n + 9]) + sensor_1y
    f10 = -sensor_1x
    f11 = -sensor_1y
    f12 = shaft_2x + ball_2x
    f13 = shaft_2y + ball_2y
    f14 = -ball_2x - (kh * y[14] + ch * y[n + 14]) + sensor_2x
    f15 = -ball_2y - (kh * y[15] + ch * y[n + 15]) + sensor_2y
    f16 = -sensor_2x
    f17 = -sensor_2y

    # --- divide by the inertias, then gravity on every body (along -x)
    m = P_INV_MASS
    a10 = f10 * p[m + 10] - GRAVITY
    a11 = f11 * p[m + 11]
    a16 = f16 * p[m + 16] - GRAVITY
    a17 = f17 * p[m + 17]
    for i in range(n):
        dydt[i] = y[n + i]
    dydt[n + 0] = f0 * p[m + 0] - GRAVITY
    dydt[n + 1] = f1 * p[m + 1]
    dydt[n + 2] = f2 * p[m + 2]
    dydt[n + 3] = f3 * p[m + 3] - GRAVITY
    dydt[n + 4] = f4 * p[m + 4]
    dydt[n + 5] = f5 * p[m + 5]
    dydt[n + 6] = f6 * p[m + 6] - GRAVITY
    dydt[n + 7] = f7 * p[m + 7]
    dydt[n + 8] = f8 * p[m + 8] - GRAVITY
    dydt[n + 9] = f9 * p[m + 9]
    dydt[n + 10] = a10
    dydt[n + 11] = a11
    dydt[n + 12] = f12 * p[m + 12] - GRAVITY
    dydt[n + 13] = f13 * p[m + 13]
    dydt[n + 14] = f14 * p[m + 14] - GRAVITY
    dydt[n + 15] = f15 * p[m + 15]
    dydt[n + 16] = a16
    dydt[n + 17] = a17

    if want_out:
        # kinematic acceleration of the sensor mass: what an AC-coupled (IEPE)
        # accelerometer reports, so no 1 g offset on the vertical channels
        out[C_ACC_1X] = a10
        out[C_ACC_1Y] = a11
        out[C_ACC_2X] = a16
        out[C_ACC_2Y] = a17
        out[C_MESH_FORCE] = f_mesh
        out[C_MESH_STIFFNESS] = k_mesh
        out[C_TE] = delta


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs(
    y: np.ndarray,
    phi: float,
    trig: np.ndarray,
    p: np.ndarray,
    table: np.ndarray,
    cos_off: np.ndarray,
    sin_off: np.ndarray,
    dydt: np.ndarray,
    out: np.ndarray,
) -> None:
    """Time derivative of the state ``y``; see :func:`_rhs` (for use from Python)."""
    _rhs(y, phi, trig, p, table, cos_off, sin_off, dydt, out, True)


@nb.njit(cache=True, fastmath=True, error_model="numpy", inline="always")
def _rotate(trig: np.ndarray, inc: np.ndarray, target: np.ndarray) -> None:
    """cos/sin of each phase advanced by the angles whose cos/sin are in ``inc``."""
    for k in range(3):
        c = trig[2 * k]
        s = trig[2 * k + 1]
        target[2 * k] = c * inc[2 * k] - s * inc[2 * k + 1]
        target[2 * k + 1] = s * inc[2 * k] + c * inc[2 * k + 1]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def advance(
    y: np.ndarray,
    phases: np.ndarray,
    p: np.ndarray,
    table: np.ndarray,
    cos_off: np.ndarray,
    sin_off: np.ndarray,
    dt: float,
    steps_per_sample: int,
    n_samples: int,
    fir: np.ndarray,
    history: np.ndarray,
    history_pos: np.ndarray,
    out: np.ndarray,
    states: np.ndarray,
) -> None:
    """Advance ``n_samples`` output samples with classical RK4.

    Everything it calls is inlined by numba (``inline="always"``), so its
    machine code depends on its own source only. A separately compiled callee
    would be inlined by LLVM or not depending on whether it came from numba's
    cache, and with fastmath the rounding, hence the samples, would depend on
    the cache's history; a live node and an offline run must agree exactly.

    ``history`` is a (2 L, N_RAW) double-written ring of the raw channels at
    the internal rate; each output sample is the FIR ``fir`` (L taps) applied
    to its last L entries, once every ``steps_per_sample`` steps (a polyphase
    decimator). ``y``, ``phases``, ``history`` and ``history_pos`` are updated
    in place so the next call continues without a seam. ``out`` is
    (n_samples, N_RAW); ``states`` is (n_samples, N_STATE + N_PHASES) or empty:
    the state and nominal phases at the end of each sample's last step (unfiltered).
    """
    n_taps = fir.shape[0]
    stages = np.empty((4, N_STATE))  # the four RK4 slopes
    tmp = np.empty(N_STATE)
    trig_at = np.empty((3, 6))  # cos/sin of the phases at t, t + dt/2, t + dt
    inc_half = np.empty(6)
    inc_full = np.empty(6)
    raw = np.empty(N_RAW)
    omega = np.empty(3)
    omega[0] = p[P_OMEGA1]
    omega[1] = p[P_OMEGA1] * p[P_CAGE_RATIO]
    omega[2] = p[P_OMEGA2] * p[P_CAGE_RATIO]
    half = 0.5 * dt
    sixth = dt / 6.0
    for k in range(3):
        inc_half[2 * k] = math.cos(omega[k] * half)
        inc_half[2 * k + 1] = math.sin(omega[k] * half)
        inc_full[2 * k] = math.cos(omega[k] * dt)
        inc_full[2 * k + 1] = math.sin(omega[k] * dt)
    pos = history_pos[0]
    record = states.shape[0] > 0
    for sample in range(n_samples):
        for _ in range(steps_per_sample):
            phi = phases[PH_PINION]
            for k in range(3):
                trig_at[0, 2 * k] = math.cos(phases[k])
                trig_at[0, 2 * k + 1] = math.sin(phases[k])
            _rotate(trig_at[0], inc_half, trig_at[1])
            _rotate(trig_at[0], inc_full, trig_at[2])
            # one call site for the four stages, so the inlined right-hand side
            # is compiled once (four copies quadruple numba's first compile)
            for stage in range(4):
                if stage == 0:
                    for i in range(N_STATE):
                        tmp[i] = y[i]
                    at, shift = 0, 0.0
                else:
                    h = dt if stage == 3 else half
                    previous = stages[stage - 1]
                    for i in range(N_STATE):
                        tmp[i] = y[i] + h * previous[i]
                    at, shift = (2, dt) if stage == 3 else (1, half)
                # the raw channels are those of the step's start: only stage 1 writes them
                _rhs(tmp, phi + omega[0] * shift, trig_at[at], p, table, cos_off, sin_off,
                     stages[stage], raw, stage == 0)  # fmt: skip
            # the pinion angle travels through the filter as its cosine and sine,
            # so it gets the same delay as every other channel
            raw[C_ANGLE_COS] = math.cos(phi + y[2])
            raw[C_ANGLE_SIN] = math.sin(phi + y[2])
            for i in range(N_STATE):
                slope = stages[0, i] + 2.0 * stages[1, i] + 2.0 * stages[2, i] + stages[3, i]
                y[i] += sixth * slope
            # wrap the phases so float64 keeps its resolution over hours; the
            # usual one-turn case by subtraction, which is exact (Sterbenz) and
            # so equal to x % TWO_PI, without the much slower fmod call
            for k in range(3):
                x = phases[k] + omega[k] * dt
                if TWO_PI <= x < 2.0 * TWO_PI:
                    x -= TWO_PI
                elif not 0.0 <= x < TWO_PI:
                    x = x % TWO_PI
                phases[k] = x
            # raw channels at the start of this step, written twice into the ring
            for c in range(N_RAW):
                history[pos, c] = raw[c]
                history[pos + n_taps, c] = raw[c]
            pos += 1
            if pos == n_taps:
                pos = 0
        for c in range(N_RAW):
            out[sample, c] = 0.0
        for k in range(n_taps):
            weight = fir[k]
            for c in range(N_RAW):
                out[sample, c] += weight * history[pos + k, c]
        if record:
            for i in range(N_STATE):
                states[sample, i] = y[i]
            for k in range(N_PHASES):
                states[sample, N_STATE + k] = phases[k]
    history_pos[0] = pos
