"""Spur gear mesh between a driving and a driven gear body, tooth pair by tooth pair.

Transmission error, with ``n`` the unit vector of the line of action (the
direction of the force on the driver), ``s`` the sense in which the driver
turns and ``w`` the whirl of a cracked shaft along the line (paper eqs 43-46)::

    delta = n . (r_driven - r_driver) + s (r_b1 theta_1 + r_b2 theta_2) - w

Pairs (the per-pair contact of issue 10). From the angle the driver has
reached (its nominal phase plus ``s`` times its rotation deviation) the mesh
cycle ``m = floor(theta_1 z1 / 2 pi)`` and the fraction ``f`` of it; from the
driven gear's own reached angle its cycle count ``n`` (the nearest integer to
``theta_2 z2 / 2 pi - f``, which tracks the driven teeth over the hunting
period). Pair ``j = 0 .. ceil(epsilon) - 1`` is driver tooth ``(m - j) mod z1``
with driven tooth ``(n - j) mod z2``, ``x = f + j`` mesh periods into its
engagement, in contact while ``x < epsilon`` (to the grid's resolution: the
pair enters over one grid step, ``1 / points_per_period`` of a mesh period,
before ``x = 0`` and leaves over the step after the last grid point inside
the path of contact, its stiffness ramped linearly, as the interpolation of the
classical stiffness table always did; a sharp switch would fall at a
different place within the integrator step from one mesh period to the next,
repeating once per revolution, and put a spurious shaft-rate line into a
perfect gearbox). Each pair has

- its own stiffness, the series combination of the driver tooth's compliance,
  the driven tooth's and the Hertz compliance on the loaded width (the
  narrower of the two teeth's), each tooth's from its own curve row
  (:mod:`..tooth_contact`), so a fault on either gear combines::

      k_i = 1 / (c_driver(x) + c_driven(x) + c_hertz(x) g(w_i))

  with ``g`` the load-dependent line-contact width factor
  (:func:`..tooth_contact.hertz_width_factor`); a pair with no loaded width
  carries nothing;
- its own separation ``e_i``: both teeth's separation profiles (a spall's
  floor) and pitch deviations, plus the eccentricities of both gears
  projected on the line of action (``E cos(theta - phase)`` of each gear,
  common to all pairs);
- its own loss of contact, with a stiffness-proportional damping law
  ``c_i = beta k_i``, ``beta = c_m / mean(k_m)`` (so the pairs' damping sums to
  the mesh damping ``c_m`` on average over a mesh period)::

      F = sum_i F_i,   F_i = max(0, k_i (delta - e_i) + c_i d(delta - e_ecc)/dt)  if delta > e_i
      F_i = 0 otherwise

  (no tension; the rates of the step-like profiles, pitch and spall, are not
  taken: their edges are impacts);
- for the teeth next to one whose pair loses contact over part of its
  engagement (a missing or chipped tooth, a full-width spall; flagged in the
  tooth maps), a corner contact outside the path of contact: before entry the
  driven tooth's tip corner, after exit the driver's, touch once ``delta``
  exceeds the corner separation ``e_c`` (:func:`..tooth_contact.corner_separation`),
  ``F_c = (1 - ramp) k (delta - e_i - e_c)``, with its torque
  ``F_c de_c/dtheta_1`` on the driver (the gradient of ``k (delta - e)^2 / 2``).
  Elsewhere the classical engagement above holds unchanged;
- the coast flanks, once the gear has run ahead of the pinion by the normal
  backlash ``B`` (``gears.backlash``): along their own line of action ``n_c``
  (``n`` mirrored about the line of centres), ``delta_c = n_c . (r_driven -
  r_driver) - s (r_b1 theta_1 + r_b2 theta_2) - B``, ``F_c = max(0, k_m
  delta_c + c_m d(delta_c)/dt)`` with the mean mesh stiffness and the mesh
  damping (not per pair: only a rattling mesh gets there). The driver takes
  ``+F_c n_c`` and ``+s F_c r_b1``, the driven gear ``-F_c n_c`` and
  ``+s F_c r_b2``. Without them a rattling gear flew ahead without bound.

Contact events (see :mod:`..assemble`): each engaged pair's code (which
stretch of its engagement it is on: ramped in, full, ramped out; whether it
carries force; whether its corner does), by driver tooth, and whether the
coast flanks touch. Where any of them changes the force law has a corner or
a jump, and the integrator takes that step again in sub-steps.

The driver takes ``+F n`` and the torque ``-s F r_b1``, the driven gear ``-F n``
and ``-s F r_b2``. The published channels are ``F``, the stiffness of the pairs
in contact ``sum_i k_i [delta > e_i]`` and ``delta``; their decimation is the
window mean (see :mod:`..assemble`), which cannot overshoot. All tooth data
are runtime arrays (:meth:`.ToothContact.kernel_tables`), so a fault or an
error changes between chunks without recompiling. For the paper's pair
``n = (cos a, -sin a)``.

>>> float(mesh_contact_force(1e-6, 0.0, 6.6e8, 1000.0))
660.0
>>> float(mesh_contact_force(-1e-6, 0.0, 6.6e8, 1000.0))
0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from ..bodies import DofLayout
from ..tooth_contact import ToothContact
from .base import LAW_OPTIONS, Emitter

TWO_PI = 2.0 * math.pi


@nb.njit(**LAW_OPTIONS)
def table_lookup(table: np.ndarray, angle: float) -> float:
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


@nb.njit(**LAW_OPTIONS)
def mesh_deflection(
    dx: float, dy: float, theta_driver: float, theta_driven: float,
    nx: float, ny: float, lever_driver: float, lever_driven: float, excitation: float,
) -> float:  # fmt: skip
    """``delta`` (m) from the driven-minus-driver displacement ``(dx, dy)`` and the
    rotations; ``lever_*`` are ``s r_b``. Also gives the rate from the velocities."""
    return (
        dx * nx + dy * ny + lever_driver * theta_driver + lever_driven * theta_driven - excitation
    )


@nb.njit(**LAW_OPTIONS)
def mesh_contact_force(delta: float, rate: float, stiffness: float, damping: float) -> float:
    """Force of one pair (N, >= 0): Kelvin-Voigt while in contact, nothing in tension."""
    force = 0.0
    if delta > 0.0:
        force = stiffness * delta + damping * rate
        if force < 0.0:
            force = 0.0
    return force


@nb.njit(**LAW_OPTIONS)
def _curve(values: np.ndarray, start: int, i: int, frac: float) -> float:
    return values[start + i] + frac * (values[start + i + 1] - values[start + i])


@nb.njit(**LAW_OPTIONS)
def hertz_factor(width: float, log_term: float) -> float:
    """:func:`..tooth_contact.hertz_width_factor` for the kernel (``width`` in (0, 1])."""
    if width >= 1.0:
        return 1.0
    lost = -math.log(width)
    rest = log_term - lost
    if rest < 0.0:
        rest = 0.0
    return rest / (width * log_term)


@nb.njit(**LAW_OPTIONS)
def _wrap(index: int, period: int) -> int:
    """``index mod period``; the usual case (within one period) without a division."""
    if index < 0:
        index += period
    elif index >= period:
        index -= period
    if index < 0 or index >= period:
        index %= period
    return index


@nb.njit(**LAW_OPTIONS)
def mesh_cycles(
    angle_driver: float, angle_driven: float, teeth_driver: float, teeth_driven: float
) -> tuple[int, float, int]:
    """The driver's mesh cycle ``m``, the fraction ``f`` of it and the driven
    gear's cycle ``n`` (module docstring), from the two reached angles (rad)."""
    u = angle_driver * teeth_driver * (1.0 / TWO_PI)
    m = math.floor(u)
    f = u - m
    n = math.floor(angle_driven * teeth_driven * (1.0 / TWO_PI) - f + 0.5)
    return int(m), f, int(n)


@nb.njit(**LAW_OPTIONS)
def pairs_at(
    first: int, last: int, m: int, f: float, n: int, delta: float, rate: float,
    driver_rows: np.ndarray, driven_rows: np.ndarray, driver_teeth: np.ndarray,
    driven_teeth: np.ndarray, hertz: np.ndarray, teeth_driver: float, teeth_driven: float,
    points_per_period: float, damping_per_stiffness: float, eccentricity: float,
) -> tuple[float, float, int, float, int]:  # fmt: skip
    """Pairs ``j = first .. last - 1``: their summed force (N), summed stiffness in
    contact (N/m), the driver tooth of the last of them (-1: not engaged) and their
    summed corner force times the rate of the corner separation per grid step
    (N m / step, see :func:`mesh_pairs_force`), at the cycles of :func:`mesh_cycles`;
    see the module docstring. ``j = -1`` is the pair about to enter.
    ``eccentricity``: both gears' offsets on the line of action now (m);
    ``rate``: d(delta - eccentricity)/dt.

    One loop with ``continue``, not a function per pair: numba inlines a call at
    the IR level and then counts a reference on each array argument at each of
    its exits, which cost several times the pair's own arithmetic in the kernel
    (benchmarks/element_kernel.py)."""
    grid = hertz.shape[0] // 4
    pattern = 0
    force_sum = 0.0
    k_sum = 0.0
    slope_sum = 0.0
    last_tooth = -1
    for j in range(first, last):
        pos = (f + j) * points_per_period
        # beyond the corner tables (a mesh period before entry, a period and more
        # after exit) the corners are millimetres apart
        if pos <= -(grid - 1.0) or pos >= 2.0 * grid - 3.0:
            last_tooth = -1
            continue
        tooth_d = _wrap(m - j, int(teeth_driver))
        tooth_g = _wrap(n - j, int(teeth_driven))
        corners = driver_teeth[3 * tooth_d + 2] + driven_teeth[3 * tooth_g + 2] > 0.0
        if not corners and (pos <= -1.0 or pos >= grid - 1.0):
            last_tooth = -1
            continue
        # engaged from one grid step before x = 0 to the grid's last point, ramped
        # in and out over that step (see the module docstring); with ``corners``
        # the corner contact outside the path of contact has the rest of the weight
        ramp = 1.0
        corner = 0.0
        corner_slope = 0.0  # d(corner)/d(pos)
        stretch = 2  # of the engagement: 1 ramped in, 2 full, 3 ramped out
        if pos < 0.0:
            stretch = 1
            ramp = pos + 1.0 if pos > -1.0 else 0.0
            i = 0
            frac = 0.0
            if corners:
                corner, corner_slope = _corner(hertz, 2 * grid, -pos)
                corner_slope = -corner_slope
        else:
            i = int(pos)
            if i > grid - 2:
                i = grid - 2
            frac = pos - i
            if frac > 1.0:
                frac = 1.0
            if pos > grid - 2:
                stretch = 3
                ramp = (grid - 1) - pos if pos < grid - 1 else 0.0
                if corners:
                    corner, corner_slope = _corner(hertz, 3 * grid, pos - (grid - 2))
        row_d = int(driver_teeth[3 * tooth_d]) * 3 * grid
        row_g = int(driven_teeth[3 * tooth_g]) * 3 * grid
        width = min(_curve(driver_rows, row_d + 2 * grid, i, frac),
                    _curve(driven_rows, row_g + 2 * grid, i, frac))  # fmt: skip
        if width <= 0.0:
            last_tooth = tooth_d
            continue
        code = stretch
        separation = (
            _curve(driver_rows, row_d + grid, i, frac) + _curve(driven_rows, row_g + grid, i, frac)
            + driver_teeth[3 * tooth_d + 1] + driven_teeth[3 * tooth_g + 1] + eccentricity
        )  # fmt: skip
        gap = delta - separation
        if gap <= 0.0:
            last_tooth = tooth_d
            continue
        hertz_now = _curve(hertz, 0, i, frac)
        if width < 1.0:
            hertz_now *= hertz_factor(width, _curve(hertz, grid, i, frac))
        compliance = (
            _curve(driver_rows, row_d, i, frac) + _curve(driven_rows, row_g, i, frac) + hertz_now
        )
        k = ramp / compliance
        force = mesh_contact_force(gap, rate, k, damping_per_stiffness * k)
        if force > 0.0:
            code += 4
        slope = 0.0
        if corners and ramp < 1.0 and gap > corner:
            k_corner = (1.0 - ramp) / compliance
            corner_force = mesh_contact_force(
                gap - corner, rate, k_corner, damping_per_stiffness * k_corner
            )
            force += corner_force
            if corner_force > 0.0:
                code += 8
            k += k_corner
            slope = corner_force * corner_slope
        force_sum += force
        k_sum += k
        slope_sum += slope
        last_tooth = tooth_d
        # by tooth, not by j: the pairs' j shift by one as a mesh cycle begins,
        # and nothing changes in their laws there
        pattern += code << (4 * (tooth_d & 7))
    return force_sum, k_sum, last_tooth, slope_sum, pattern


@nb.njit(**LAW_OPTIONS)
def pair_at(
    j: int, m: int, f: float, n: int, delta: float, rate: float,
    driver_rows: np.ndarray, driven_rows: np.ndarray, driver_teeth: np.ndarray,
    driven_teeth: np.ndarray, hertz: np.ndarray, teeth_driver: float, teeth_driven: float,
    points_per_period: float, damping_per_stiffness: float, eccentricity: float,
) -> tuple[float, float, int, float, int]:  # fmt: skip
    """Pair ``j``'s force (N), its stiffness if in contact (N/m, else 0), its driver
    tooth (-1: not engaged), its corner term and its contact code: :func:`pairs_at`
    of it alone."""
    return pairs_at(j, j + 1, m, f, n, delta, rate, driver_rows, driven_rows, driver_teeth,
                    driven_teeth, hertz, teeth_driver, teeth_driven, points_per_period,
                    damping_per_stiffness, eccentricity)  # fmt: skip


@nb.njit(**LAW_OPTIONS)
def _corner(hertz: np.ndarray, start: int, steps: float) -> tuple[float, float]:
    """The corner separation ``steps`` grid steps outside the path of contact (m)
    and its rate per step, from the table row at ``start``
    (:func:`..tooth_contact.corner_separation`)."""
    i = int(steps)
    return _curve(hertz, start, i, steps - i), hertz[start + i + 1] - hertz[start + i]


@nb.njit(**LAW_OPTIONS)
def mesh_pair(
    j: int, delta: float, rate: float, angle_driver: float, angle_driven: float,
    driver_rows: np.ndarray, driven_rows: np.ndarray, driver_teeth: np.ndarray,
    driven_teeth: np.ndarray, hertz: np.ndarray, teeth_driver: float, teeth_driven: float,
    points_per_period: float, damping_per_stiffness: float, eccentricity: float,
) -> tuple[float, float, int, float, int]:  # fmt: skip
    """:func:`pair_at` from the two gears' reached angles (rad)."""
    m, f, n = mesh_cycles(angle_driver, angle_driven, teeth_driver, teeth_driven)
    return pair_at(j, m, f, n, delta, rate, driver_rows, driven_rows, driver_teeth,
                   driven_teeth, hertz, teeth_driver, teeth_driven, points_per_period,
                   damping_per_stiffness, eccentricity)  # fmt: skip


@nb.njit(**LAW_OPTIONS)
def mesh_pairs_force(
    pairs: int, delta: float, rate: float, angle_driver: float, angle_driven: float,
    driver_rows: np.ndarray, driven_rows: np.ndarray, driver_teeth: np.ndarray,
    driven_teeth: np.ndarray, hertz: np.ndarray, teeth_driver: float, teeth_driven: float,
    points_per_period: float, damping_per_stiffness: float, eccentricity: float,
) -> tuple[float, float, float, int]:  # fmt: skip
    """The mesh force (N), the stiffness of the pairs in contact (N/m), the
    corner contacts' torque on the driver's angle (N m per unit of ``sense``)
    and the pairs' contact pattern (:func:`pairs_at`):
    the sums over the pair about to enter and the ``pairs`` that can be engaged
    at once (:func:`pairs_at`).

    A corner contact's force ``F = k (delta - e(theta_1))`` is the gradient of
    ``k (delta - e)^2 / 2``; its corner separation ``e`` falls as the driver
    turns, so besides ``-F r_b1`` the driver takes ``F de/dtheta_1``. Without
    it every corner impact would add ``F de`` of work that nothing supplied."""
    m, f, n = mesh_cycles(angle_driver, angle_driven, teeth_driver, teeth_driven)
    force, stiffness, _, slope, pattern = pairs_at(-1, pairs, m, f, n, delta, rate, driver_rows,
                                          driven_rows, driver_teeth, driven_teeth, hertz,
                                          teeth_driver, teeth_driven, points_per_period,
                                          damping_per_stiffness, eccentricity)  # fmt: skip
    return force, stiffness, slope * points_per_period * teeth_driver * (1.0 / TWO_PI), pattern


@dataclass(frozen=True, eq=False)
class GearMesh:
    """Mesh of ``driver`` (base radius ``base_radius_driver``) with ``driven``.

    ``contact``: the per-tooth data (:class:`..tooth_contact.ToothContact`).
    ``phase`` and ``driven_phase`` name the two gears' nominal phases (each in
    its own sense of rotation). ``damping`` (N s/m): the mesh damping ``c_m``;
    ``mean_stiffness`` (N/m): the healthy mean mesh stiffness it is scaled by
    per pair. ``whirl`` (m): amplitude of the excitation ``w = whirl cos(phase +
    whirl_angle)``, ``whirl_angle`` the crack's initial angle theta, the same as
    in its breathing (paper eqs 38-46). Every rate of a nominal angle (the
    whirl's, the eccentricities') scales with the speed of the moment (the
    operating profile's speed factor).
    """

    name: str
    driver: str
    driven: str
    phase: str
    driven_phase: str
    base_radius_driver: float
    base_radius_driven: float
    line_of_action: tuple[float, float]
    sense: float
    damping: float
    mean_stiffness: float
    contact: ToothContact
    whirl: float = 0.0
    whirl_angle: float = 0.0
    phase_speed: float = 0.0
    channels: bool = True
    backlash: float = 1.39e-4

    def bodies(self) -> tuple[str, ...]:
        return (self.driver, self.driven)

    @property
    def table(self) -> np.ndarray:
        """The classical mesh stiffness (N/m) over one driver revolution (ideal
        teeth, every pair geometrically in contact), ``z1 * points_per_period``
        points: for the linearisation and the static start's first guess."""
        c = self.contact
        n = c.teeth_driver * c.points_per_period
        return c.geometric_stiffness(np.arange(n) * (TWO_PI / n))

    def parameters(self) -> dict[str, float]:
        c = self.contact
        omega_driven = self.phase_speed * c.teeth_driver / c.teeth_driven
        e1, p1 = c.driver_eccentricity, c.driver_eccentricity_phase
        e2, p2 = c.driven_eccentricity, c.driven_eccentricity_phase
        return {
            "nx": self.line_of_action[0],
            "ny": self.line_of_action[1],
            "lever_driver": self.sense * self.base_radius_driver,
            "lever_driven": self.sense * self.base_radius_driven,
            "sense": self.sense,
            # w = A cos(phi + theta) = A cos(theta) cos(phi) - A sin(theta) sin(phi)
            "whirl": self.whirl * math.cos(self.whirl_angle),
            "whirl_quadrature": self.whirl * math.sin(self.whirl_angle),
            "whirl_rate": -self.whirl * math.cos(self.whirl_angle) * self.phase_speed,
            "whirl_rate_quadrature": -self.whirl * math.sin(self.whirl_angle) * self.phase_speed,
            "teeth_driver": float(c.teeth_driver),
            "teeth_driven": float(c.teeth_driven),
            "points_per_period": float(c.points_per_period),
            "damping_per_stiffness": self.damping / self.mean_stiffness,
            # E cos(theta - phase) = (E cos phase) cos theta + (E sin phase) sin theta
            "ecc_driver_cos": e1 * math.cos(p1),
            "ecc_driver_sin": e1 * math.sin(p1),
            "ecc_driven_cos": e2 * math.cos(p2),
            "ecc_driven_sin": e2 * math.sin(p2),
            "omega_driver": self.phase_speed,
            "omega_driven": omega_driven,
            # the coast flanks: their line of action mirrored about the line of
            # centres (tangential part reversed, separating part kept)
            "coast_nx": -self.line_of_action[0],
            "coast_ny": self.line_of_action[1],
            "backlash": self.backlash,
            "coast_stiffness": self.mean_stiffness,
            "coast_damping": self.damping,
        }

    def linear_terms(
        self, layout: DofLayout, static: bool = False
    ) -> list[tuple[np.ndarray, float, float]]:
        """``(u, k, c)`` along the transmission error, at the table's largest
        stiffness (``static``: at its first entry, where a run starts)."""
        u = np.zeros(layout.n_dof)
        nx, ny = self.line_of_action
        u[layout.index(self.driven, "x")] += nx
        u[layout.index(self.driven, "y")] += ny
        u[layout.index(self.driver, "x")] -= nx
        u[layout.index(self.driver, "y")] -= ny
        u[layout.index(self.driver, "rotation")] += self.sense * self.base_radius_driver
        u[layout.index(self.driven, "rotation")] += self.sense * self.base_radius_driven
        table = self.table
        k = float(table[0]) if static else float(np.max(table))
        return [(u, k, self.damping)]

    def emit(self, out: Emitter) -> None:
        p, g = self.driver, self.driven
        nx, ny = out.param("nx"), out.param("ny")
        lp, lg = out.param("lever_driver"), out.param("lever_driven")
        e, de = out.var("e"), out.var("de")
        ecc, decc = out.var("ecc"), out.var("decc")
        delta, rate, k, f = out.var("delta"), out.var("rate"), out.var("k"), out.var("f")
        c1, s1 = out.cos_phase(self.phase), out.sin_phase(self.phase)
        c2, s2 = out.cos_phase(self.driven_phase), out.sin_phase(self.driven_phase)
        speed = out.operating("speed")
        out.line(f"{e} = {out.param('whirl')} * {c1} - {out.param('whirl_quadrature')} * {s1}")
        out.line(
            f"{de} = ({out.param('whirl_rate')} * {s1} + "
            f"{out.param('whirl_rate_quadrature')} * {c1}) * {speed}"
        )
        # both eccentricities on the line of action, at the nominal angles
        dc, ds = out.param("ecc_driver_cos"), out.param("ecc_driver_sin")
        gc, gs = out.param("ecc_driven_cos"), out.param("ecc_driven_sin")
        out.line(f"{ecc} = {dc} * {c1} + {ds} * {s1} + {gc} * {c2} + {gs} * {s2}")
        out.line(
            f"{decc} = ({out.param('omega_driver')} * ({ds} * {c1} - {dc} * {s1}) + "
            f"{out.param('omega_driven')} * ({gs} * {c2} - {gc} * {s2})) * {speed}"
        )
        out.line(
            f"{delta} = mesh_deflection({out.pos(g, 'x')} - {out.pos(p, 'x')}, "
            f"{out.pos(g, 'y')} - {out.pos(p, 'y')}, {out.pos(p, 'rotation')}, "
            f"{out.pos(g, 'rotation')}, {nx}, {ny}, {lp}, {lg}, {e})"
        )
        out.line(
            f"{rate} = mesh_deflection({out.vel(g, 'x')} - {out.vel(p, 'x')}, "
            f"{out.vel(g, 'y')} - {out.vel(p, 'y')}, {out.vel(p, 'rotation')}, "
            f"{out.vel(g, 'rotation')}, {nx}, {ny}, {lp}, {lg}, {de} + {decc})"
        )
        tables = [out.table() for _ in range(5)]
        sense = out.param("sense")
        corner, contacts = out.var("corner"), out.var("contacts")
        out.line(
            f"{f}, {k}, {corner}, {contacts} = mesh_pairs_force({self.contact.max_pairs}, "
            f"{delta}, {rate}, "
            f"{out.phase(self.phase)} + {sense} * {out.pos(p, 'rotation')}, "
            f"{out.phase(self.driven_phase)} - {sense} * {out.pos(g, 'rotation')}, "
            f"{', '.join(tables)}, {out.param('teeth_driver')}, {out.param('teeth_driven')}, "
            f"{out.param('points_per_period')}, "
            f"{out.param('damping_per_stiffness')}, {ecc})"
        )
        # the coast flanks, once the gear has run ahead by the backlash
        cx, cy = out.param("coast_nx"), out.param("coast_ny")
        coast = out.var("coast")
        out.line(
            f"{coast} = mesh_contact_force(mesh_deflection({out.pos(g, 'x')} - "
            f"{out.pos(p, 'x')}, {out.pos(g, 'y')} - {out.pos(p, 'y')}, "
            f"{out.pos(p, 'rotation')}, {out.pos(g, 'rotation')}, {cx}, {cy}, -{lp}, -{lg}, "
            f"{out.param('backlash')}), mesh_deflection({out.vel(g, 'x')} - "
            f"{out.vel(p, 'x')}, {out.vel(g, 'y')} - {out.vel(p, 'y')}, "
            f"{out.vel(p, 'rotation')}, {out.vel(g, 'rotation')}, {cx}, {cy}, -{lp}, -{lg}, "
            f"0.0), {out.param('coast_stiffness')}, {out.param('coast_damping')})"
        )
        out.event(contacts)
        out.event(f"({coast} > 0.0)")
        out.force(p, "x", f"+{f} * {nx} + {coast} * {cx}")
        out.force(p, "y", f"+{f} * {ny} + {coast} * {cy}")
        out.force(p, "rotation", f"-{f} * {lp} + {corner} * {sense} + {coast} * {lp}")
        out.force(g, "x", f"-{f} * {nx} - {coast} * {cx}")
        out.force(g, "y", f"-{f} * {ny} - {coast} * {cy}")
        out.force(g, "rotation", f"-{f} * {lg} + {coast} * {lg}")
        # the guard bounds the transmission error without the whirl (micrometres)
        out.guard("transmission error", (
            f"mesh_deflection({out.pos(g, 'x')} - {out.pos(p, 'x')}, "
            f"{out.pos(g, 'y')} - {out.pos(p, 'y')}, {out.pos(p, 'rotation')}, "
            f"{out.pos(g, 'rotation')}, {nx}, {ny}, {lp}, {lg}, 0.0)"
        ), every_sample=True)  # fmt: skip
        if self.channels:
            out.channel(f"{self.name}.force", f, decimation="mean")
            out.channel(f"{self.name}.stiffness", k, decimation="mean")
            out.channel(f"{self.name}.transmission_error", delta, decimation="mean")

    def pair_forces(
        self, states: np.ndarray, phase: np.ndarray, driven_phase: np.ndarray,
        layout: DofLayout, speed_factor: np.ndarray | float = 1.0,
    ) -> np.ndarray:  # fmt: skip
        """Force carried by each driver tooth (N), ``(n, z1)``, from recorded states
        (``(n, 2 n_dof)``), the two gears' nominal phases of each row (rad) and
        the operating profile's speed factor of each row, by the integrator's
        own law (:func:`mesh_pair`), so the teeth's forces sum to the mesh force."""
        y = np.atleast_2d(np.asarray(states, dtype=np.float64))
        n = layout.n_dof
        columns = [layout.index(b, q) for b in (self.driver, self.driven)
                   for q in ("x", "y", "rotation")]  # fmt: skip
        p = self.parameters()
        tables = self.contact.kernel_tables()
        speed_factor = np.ascontiguousarray(
            np.broadcast_to(np.asarray(speed_factor, dtype=np.float64), (y.shape[0],))
        )
        return pair_forces_of(
            np.ascontiguousarray(y[:, columns]),
            np.ascontiguousarray(y[:, [n + c for c in columns]]),
            np.ascontiguousarray(phase, dtype=np.float64),
            np.ascontiguousarray(driven_phase, dtype=np.float64),
            np.array([p[key] for key in _DIAGNOSTIC_PARAMETERS]), self.contact.max_pairs,
            speed_factor, *tables,
        )  # fmt: skip


_DIAGNOSTIC_PARAMETERS = (
    "nx", "ny", "lever_driver", "lever_driven", "sense", "whirl", "whirl_rate",
    "teeth_driver", "teeth_driven", "points_per_period",
    "damping_per_stiffness", "ecc_driver_cos", "ecc_driver_sin", "ecc_driven_cos",
    "ecc_driven_sin", "omega_driver", "omega_driven", "whirl_quadrature",
    "whirl_rate_quadrature",
)  # fmt: skip


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def pair_forces_of(
    q: np.ndarray, v: np.ndarray, phase: np.ndarray, driven_phase: np.ndarray,
    prm: np.ndarray, pairs: int, speed_factor: np.ndarray,
    driver_rows: np.ndarray, driven_rows: np.ndarray,
    driver_teeth: np.ndarray, driven_teeth: np.ndarray, hertz: np.ndarray,
) -> np.ndarray:  # fmt: skip
    """Per-driver-tooth mesh forces by the integrator's laws; ``q``, ``v``: positions
    and velocities ``(n, 6)`` of driver then driven (x, y, rotation); ``prm`` the
    parameters in :data:`_DIAGNOSTIC_PARAMETERS` order."""
    nx, ny, lever_driver, lever_driven, sense = prm[0], prm[1], prm[2], prm[3], prm[4]
    whirl, whirl_rate, whirl_q, whirl_rate_q = prm[5], prm[6], prm[17], prm[18]
    rows = q.shape[0]
    out = np.zeros((rows, int(prm[7])))
    for r in range(rows):
        c1, s1 = math.cos(phase[r]), math.sin(phase[r])
        c2, s2 = math.cos(driven_phase[r]), math.sin(driven_phase[r])
        ecc = prm[11] * c1 + prm[12] * s1 + prm[13] * c2 + prm[14] * s2
        speed = speed_factor[r]
        decc = (prm[15] * (prm[12] * c1 - prm[11] * s1)
                + prm[16] * (prm[14] * c2 - prm[13] * s2)) * speed  # fmt: skip
        w = whirl * c1 - whirl_q * s1
        dw = (whirl_rate * s1 + whirl_rate_q * c1) * speed
        delta = mesh_deflection(q[r, 3] - q[r, 0], q[r, 4] - q[r, 1], q[r, 2], q[r, 5],
                                nx, ny, lever_driver, lever_driven, w)  # fmt: skip
        rate = mesh_deflection(v[r, 3] - v[r, 0], v[r, 4] - v[r, 1], v[r, 2], v[r, 5],
                               nx, ny, lever_driver, lever_driven, dw + decc)  # fmt: skip
        for j in range(-1, pairs):
            f, _, tooth, _, _ = mesh_pair(
                j, delta, rate, phase[r] + sense * q[r, 2], driven_phase[r] - sense * q[r, 5],
                driver_rows, driven_rows, driver_teeth, driven_teeth, hertz, prm[7], prm[8],
                prm[9], prm[10], ecc,
            )  # fmt: skip
            if tooth >= 0:
                out[r, tooth] += f
    return out
