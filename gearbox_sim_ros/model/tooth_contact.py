"""Per-tooth data of a gear mesh: each tooth's curves over its engagement.

The mesh element (:mod:`.elements.gear_mesh`) follows every tooth pair on its
own. What it needs about the teeth is tabulated here, once per fault or error
change, as plain arrays (runtime data of the kernel, never compiled in):

- per gear, a few **curve rows** over the engagement, each three curves on the
  same grid: the tooth's compliance (bending + shear + axial + fillet
  foundation, m/N, :meth:`.stiffness.MeshStiffness.compliances` without the
  Hertz term), its separation profile (m, material missing from the flank
  along the line of action: a spall pocket's floor) and its loaded width (a
  fraction of the contact width ``b``: the part of the face that can carry
  load at that contact position);
- per gear, a **tooth map**: every tooth's curve row and its pitch
  deviation (:class:`.manufacturing.ToothErrors`); healthy teeth share row 0;
- the Hertz curve over the engagement: the full-width compliance of
  :func:`.stiffness.hertz_compliance` and the logarithmic term of the
  line-contact law at the pair's nominal load (see :func:`hertz_width_factor`).

The grid is the engagement fraction ``x`` (mesh periods since the pair came
into contact, ``0 <= x < epsilon``), ``points_per_period`` points per mesh
period, so ``s = s_start + x r_b1 2 pi / z1``; one extra point repeats the
last so that a lookup just before ``x = epsilon`` needs no bounds test.

Any tooth fault is a new curve row and a tooth pointing at it: a spall
(:func:`spalled_row`) here; a root crack, a chip or a missing tooth are rows
built the same way (a missing tooth: loaded width 0 over the whole
engagement).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from .config import (
    FaultConfig,
    MissingToothFault,
    SpallFault,
    ToothChipFault,
    ToothCrackFault,
)
from .manufacturing import ToothErrors
from .stiffness import (
    MeshStiffness,
    Pocket,
    member_contact_radius,
    profile_length,
    spall_pocket,
)

#: grid points per mesh period of the engagement curves
POINTS_PER_PERIOD = 200

_TOOTH_TERMS = ("bending", "shear", "axial", "fillet")


def hertz_width_factor(width_fraction: float, log_term: float) -> float:
    """Hertz compliance on a loaded width ``w b`` relative to the full width ``b``
    at the same pair force, by the load-dependent line-contact law.

    For two elastic cylinders (radii of curvature rho1, rho2) pressed together
    by a load P' per unit length, the approach of the two bodies is (Puttock &
    Thwaite 1969, *Elastic compression of spheres and cylinders at point and
    line contact*, CSIRO; reviewed by Pereira, Ramalho & Ambrosio 2011,
    Nonlinear Dyn. 63:681-697)::

        delta = P' / (pi E_c) [ln(8 rho1 / a) + ln(8 rho2 / a) - 1]
        a = 2 sqrt(P' R / (pi E_c)),  R = rho1 rho2 / (rho1 + rho2),
        1 / E_c = 2 (1 - nu^2) / E

    with ``a`` the Hertz half width. ``log_term`` is ``ln(64 rho1 rho2 / a^2) - 1``
    at full width; the load per length on ``w b`` is ``1 / w`` times larger, so
    ``a^2`` grows by ``1 / w`` and the compliance per unit force by
    ``(1 / w) (log_term - ln(1 / w)) / log_term``: less than the linear
    law's ``1 / w``, because a narrower contact is more heavily loaded and the
    Hertz law stiffens with load. (The full-width level itself stays the
    linear formula of :func:`.stiffness.hertz_compliance`.)

    >>> round(hertz_width_factor(0.6, 12.0), 4)
    1.5957
    >>> hertz_width_factor(1.0, 12.0)
    1.0
    """
    if width_fraction >= 1.0:
        return 1.0
    if width_fraction <= 0.0:
        return math.inf
    lost = math.log(1.0 / width_fraction)
    return (1.0 / width_fraction) * max(log_term - lost, 0.0) / log_term


@dataclass(frozen=True, eq=False)
class ToothContact:
    """Everything the mesh element reads about its teeth (see the module docstring).

    ``driver_rows`` ``(rows, 3, grid)``, ``driven_rows`` likewise: compliance
    (m/N), separation (m), loaded width fraction. ``driver_teeth`` ``(z1, 3)``
    and ``driven_teeth`` ``(z2, 3)``: curve row, pitch deviation (m), and 1 if
    the pairs of that tooth engage by their corners outside the path of
    contact (:func:`corner_separation`; the neighbours of a tooth whose pair
    loses contact over part of its engagement), else 0.
    ``hertz`` ``(4, grid)``: full-width Hertz compliance (m/N), the line-contact
    log term at the nominal load, the corner separations outside the path of
    contact (:func:`corner_separation`). Eccentricities (m) and their phases (rad) as
    in :class:`.manufacturing.ToothErrors`.
    """

    teeth_driver: int
    teeth_driven: int
    contact_ratio: float
    points_per_period: int
    driver_rows: np.ndarray
    driven_rows: np.ndarray
    driver_teeth: np.ndarray
    driven_teeth: np.ndarray
    hertz: np.ndarray
    driver_eccentricity: float = 0.0
    driver_eccentricity_phase: float = 0.0
    driven_eccentricity: float = 0.0
    driven_eccentricity_phase: float = 0.0

    def __post_init__(self) -> None:
        # the kernel interpolates these linearly: one inf makes inf - inf = NaN there
        for name in ("driver_rows", "driven_rows", "driver_teeth", "driven_teeth", "hertz"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"ToothContact.{name} is not finite everywhere")

    @property
    def grid(self) -> int:
        return self.hertz.shape[1]

    @property
    def max_pairs(self) -> int:
        """Most pairs in contact at once, ceil(epsilon)."""
        return math.ceil(self.contact_ratio)

    def kernel_tables(self) -> tuple[np.ndarray, ...]:
        """The arrays the kernel reads, flat float64, in the order the element emits."""
        return tuple(
            np.ascontiguousarray(a, dtype=np.float64).ravel()
            for a in (self.driver_rows, self.driven_rows, self.driver_teeth,
                      self.driven_teeth, self.hertz)
        )  # fmt: skip

    def geometric_stiffness(self, angle: np.ndarray) -> np.ndarray:
        """Sum of the stiffness of every pair geometrically in contact at driver
        angles ``angle`` (rad), ideal teeth (row 0 of both), full width: the
        classical mesh stiffness table on this element's grid."""
        x0 = np.mod(np.asarray(angle, dtype=float) * self.teeth_driver / (2 * math.pi), 1.0)
        total = np.zeros_like(x0)
        last = self.grid - 1
        for j in range(-1, self.max_pairs):  # as the element: ramped over a grid step
            pos = (x0 + j) * self.points_per_period
            inside = (pos > -1.0) & (pos < last)
            ramp = np.clip(np.minimum(pos + 1.0, last - pos), 0.0, 1.0)
            i = np.clip(np.floor(pos).astype(np.int64), 0, last - 1)
            f = np.clip(pos - i, 0.0, 1.0)

            def at(curve: np.ndarray) -> np.ndarray:
                return curve[i] + f * (curve[i + 1] - curve[i])  # noqa: B023

            c = at(self.driver_rows[0, 0]) + at(self.driven_rows[0, 0]) + at(self.hertz[0])
            total += np.where(inside, ramp / c, 0.0)
        return total


def engagement_positions(mesh: MeshStiffness, points_per_period: int) -> np.ndarray:
    """Contact positions ``s`` (m) of the engagement grid (with the extra point)."""
    g = mesh.geometry
    grid = math.ceil(g.contact_ratio * points_per_period) + 1
    x = np.arange(grid) / points_per_period
    s = g.s_start + g.base_radius1 * g.mesh_angle * x
    return np.minimum(s, g.s_end)


def _tooth_compliance(terms: dict[str, np.ndarray], gear: str) -> np.ndarray:
    return np.sum([terms[f"{gear}_{t}"] for t in _TOOTH_TERMS], axis=0)


@functools.lru_cache(maxsize=32)
def _healthy_rows(mesh: MeshStiffness, points_per_period: int) -> tuple[np.ndarray, ...]:
    s = engagement_positions(mesh, points_per_period)
    terms = mesh.compliances(s)
    ones, zeros = np.ones_like(s), np.zeros_like(s)
    driver = np.stack([_tooth_compliance(terms, "pinion"), zeros, ones])
    driven = np.stack([_tooth_compliance(terms, "gear"), zeros, ones])
    for a in (s, driver, driven, terms["hertz"]):
        a.setflags(write=False)
    return s, driver, driven, terms["hertz"]


def loaded_width_fraction(mesh: MeshStiffness, pocket: Pocket, s: np.ndarray) -> np.ndarray:
    """Part of the face that carries load at each contact position on a spalled
    tooth: ``(b - w_s) / b`` where the contact radius on the pocket's member
    (``pocket.gear``) is within the pocket's band, 1 elsewhere. A spall as wide
    as the face leaves no width; the element then sees its floor instead
    (:func:`spalled_row`)."""
    g = mesh.geometry
    b = g.contact_width
    r = member_contact_radius(g, s, pocket.gear)
    band = (r >= pocket.r_low) & (r <= pocket.r_high)
    return np.where(band, max(b - pocket.width, 0.0) / b, 1.0)


def bridged_separation(mesh: MeshStiffness, pocket: Pocket, s: np.ndarray) -> np.ndarray:
    """How far (m) the partner's flank can move into a full-width pocket at
    contact positions ``s`` inside its band before it touches the spalled tooth
    again: on the pocket's floor, ``d_s``, or on the nearer of its two edges
    (measured along the spalled member's profile, ``pocket.gear``).

    Near their contact point two convex profiles part as ``h = u^2 / (2 R)`` at
    a distance ``u`` along them, ``1 / R = 1 / rho1 + 1 / rho2`` (Johnson,
    *Contact Mechanics*, 1985, section 4.1; for involutes rho1 = s and rho2 =
    |T1 T2| - s). An edge a profile length ``u`` from the contact point stops
    the gear's flank once it has moved ``u^2 / (2 R)`` past the flank's surface;
    so the separation is ``min(d_s, u^2 / (2 R))``, ``u`` the profile length to
    the nearer edge: a 1 mm long pocket is bridged at about 15 um on the paper's
    pair, far short of a 1 mm floor. It rises from 0 at each edge, so the pair
    re-contacts on the tipward edge without a step in its profile: a step, with
    the mesh deflected by it, switches a pre-compressed pair on within one
    integrator step and hands it energy it never had (the rebound that ran the
    transmission error to -1 mm).
    """
    g = mesh.geometry
    s = np.asarray(s, dtype=float)
    which = pocket.gear
    radii = np.atleast_1d(member_contact_radius(g, s, which))
    length = np.array([profile_length(g, float(r), which) for r in radii]).reshape(s.shape)
    to_edge = np.minimum(length - profile_length(g, pocket.r_low, which),
                         profile_length(g, pocket.r_high, which) - length)  # fmt: skip
    to_edge = np.maximum(to_edge, 0.0)
    rho1, rho2 = s, g.line_of_action_length - s
    reduced = rho1 * rho2 / (rho1 + rho2)
    return np.minimum(pocket.depth, to_edge**2 / (2.0 * reduced))


@functools.lru_cache(maxsize=32)
def spalled_row(mesh: MeshStiffness, spall: SpallFault, points_per_period: int) -> np.ndarray:
    """The curve row ``(3, grid)`` of the spalled tooth: a driver row for a
    spall on the pinion, a driven row for one on the gear (``spall.gear``; the
    band and the section loss on that member's profile and contact radius).

    Compliance: :meth:`MeshStiffness.compliances` with the pocket (its section
    loss, where the stiffness model applies it: every contact above the
    pocket's rootward edge, ``section_loss="outboard"``), without its Hertz
    term (the element adds Hertz from the loaded width). Across the band:

    - ``w_s < b``: the spalled width carries no load (the pocket is about 700
      times deeper than the tooth deflects), the rest of the face ``b - w_s``
      carries it: loaded width ``(b - w_s) / b``, no separation;
    - ``w_s >= b``: no flank is left in the band. The partner's flank sinks into
      the pocket only until it bridges it: it rests on the pocket's edges, or
      on its floor ``d_s`` behind the flank, whichever it meets first
      (:func:`bridged_separation`): that separation over the band, full width.
      The pair loses contact there as long as the mesh deflects less than it,
      and re-contacts with an impact on the tipward edge. A contact on the floor
      or an edge loads the tooth as the ``"section"`` model has it, whatever
      ``spall.model``: the floor is the whole face, so there are no unloaded
      slices (the slice model's ``b / (b - w_s)`` would make that compliance
      infinite, and the kernel's interpolation of it NaN: the divergence of a
      full-width spall at re-contact).
    """
    s, healthy_driver, healthy_driven, _ = _healthy_rows(mesh, points_per_period)
    which = spall.gear
    partner = "gear" if which == "pinion" else "pinion"
    healthy_partner = healthy_driven if which == "pinion" else healthy_driver
    row = (healthy_driver if which == "pinion" else healthy_driven).copy()
    pocket = spall_pocket(mesh.geometry, spall)
    if pocket is None:
        return row
    g = mesh.geometry
    r = member_contact_radius(g, s, which)
    weakened = r >= pocket.r_low
    floor_only = pocket.width >= g.contact_width
    if np.any(weakened):
        loading = dataclasses.replace(pocket, model="section") if floor_only else pocket
        row[0, weakened] = _tooth_compliance(mesh.compliances(s[weakened], loading), which)
    band = (r >= pocket.r_low) & (r <= pocket.r_high)
    if floor_only:
        row[1, band] = bridged_separation(mesh, pocket, s[band])
    else:
        row[2] = loaded_width_fraction(mesh, pocket, s)
        if pocket.model == "slice" and np.any(band):
            # slice: the partner tooth too works over the loaded width only; its extra
            # compliance, in series, is carried on this row (exact for a healthy
            # partner; a faulty partner's own row keeps its full-width terms)
            narrowed = _tooth_compliance(mesh.compliances(s[band], pocket), partner)
            row[0, band] += narrowed - healthy_partner[0, band]
    row.setflags(write=False)
    return row


#: separation (m) where a tooth has no flank at the contact point (chipped off
#: above it, or missing): ten times the divergence guard's 1 mm bound on the
#: transmission error, so that pair never touches
NO_FLANK_SEPARATION = 0.01

_TOOTH_FAULTS = ("tooth_crack", "tooth_chip", "missing_tooth")

#: a tooth whose separation reaches this anywhere (m) puts its pair out of contact
#: there and the mesh on its neighbours (a missing or chipped flank, a full-width
#: spall's pocket): several times the mesh's static deflection at the paper's
#: load (0.8-1.6 um), so the neighbours run deflected well past it
_LOSES_CONTACT = 5e-6


def _faulty_teeth(faults: FaultConfig | None) -> list[tuple[str, int]]:
    """``(gear, tooth)`` of every tooth with an active root crack, chip or missing
    tooth, each once."""
    if faults is None:
        return []
    teeth: list[tuple[str, int]] = []
    for name in _TOOTH_FAULTS:
        item = getattr(faults, name)
        if item.active and (item.gear, int(item.tooth)) not in teeth:
            teeth.append((item.gear, int(item.tooth)))
    return teeth


def tooth_fault_row(
    mesh: MeshStiffness, base: np.ndarray, which: str, tooth: int, faults: FaultConfig,
    points_per_period: int,
) -> np.ndarray:  # fmt: skip
    """The curve row ``(3, grid)`` of ``which`` tooth ``tooth`` with its tooth
    faults, from its row without them (``base``: healthy, or spalled).

    A root crack scales the row's compliance by the cracked tooth's own
    compliance over its healthy one (:meth:`MeshStiffness.tooth_compliances`,
    Tian 2004; Chen & Shao 2011), so a crack on a spalled tooth keeps the
    spall's terms; where the tooth has no flank at the contact point
    (:meth:`MeshStiffness.carries_load`: chipped off above it, or missing) the
    separation is :data:`NO_FLANK_SEPARATION` and the pair carries nothing.
    """
    s = engagement_positions(mesh, points_per_period)
    row = np.array(base, dtype=float, copy=True)
    on = [getattr(faults, n) for n in _TOOTH_FAULTS]
    on = [f for f in on if f.active and f.gear == which and int(f.tooth) == tooth]
    crack = next((f for f in on if isinstance(f, ToothCrackFault)), None)
    chip = next((f for f in on if isinstance(f, ToothChipFault)), None)
    missing = next((f for f in on if isinstance(f, MissingToothFault)), None)
    if crack is not None:
        cracked = sum(mesh.tooth_compliances(s, which, crack=crack)[t] for t in _TOOTH_TERMS)
        healthy = sum(mesh.tooth_compliances(s, which)[t] for t in _TOOTH_TERMS)
        row[0] = row[0] * (cracked / healthy)
    flank = mesh.carries_load(s, which, chip=chip, missing=missing)
    row[1, ~flank] = NO_FLANK_SEPARATION
    row.setflags(write=False)
    return row


def corner_separation(mesh: MeshStiffness, points_per_period: int) -> np.ndarray:
    """Separation (m) of a pair outside its path of contact, ``(2, grid)``: row 0
    ``k`` grid steps before its entry (the driven tooth's tip corner against
    the driver's flank), row 1 ``k`` grid steps after the grid's last point
    inside the path (the driver's tip corner against the driven flank), 0 up
    to the end of the path.

    The corner ends its tooth's involute a profile length ``u`` before the
    point where the involutes would touch on the line of action; there the two
    profiles part as ``u^2 / (2 R)`` (Johnson, *Contact Mechanics*, 1985,
    section 4.1; ``1 / R = 1 / rho1 + 1 / rho2``, rho1 = s, rho2 = |T1 T2| - s),
    which is how far the mesh must deflect for the corner to touch: a deflected
    mesh engages its next pair early and keeps its last one late (extended
    tooth contact; Ma, Pang, Chen, Wen 2015, Eng. Fail. Anal. 55:1-16). That is
    what carries the mesh over a missing tooth or a contact loss: without it the
    next pair would switch on within one grid step already pressed by the whole
    deflection, and hand the gears energy they never had.
    """
    g = mesh.geometry
    grid = math.ceil(g.contact_ratio * points_per_period) + 1
    steps = np.arange(grid, dtype=float)
    lengths = g.line_of_action_length
    pitch = g.base_pitch

    def parting(s: np.ndarray, u: np.ndarray) -> np.ndarray:
        inside = (s > 0.0) & (s < lengths)
        rho1 = np.where(inside, s, 1.0)
        reduced = rho1 * (lengths - rho1) / lengths
        return np.where(inside, u**2 / (2.0 * reduced), NO_FLANK_SEPARATION)

    # before entry: the driven tooth's involute runs on past its tip corner
    s_pre = g.s_start - steps / points_per_period * pitch
    s2_tip = lengths - g.s_start
    u_pre = ((lengths - s_pre) ** 2 - s2_tip**2) / (2.0 * g.base_radius2)
    # after exit: x = (grid - 2 + k) / points_per_period, the path ends at epsilon
    beyond = np.maximum((grid - 2 + steps) / points_per_period - g.contact_ratio, 0.0) * pitch
    s_post = g.s_end + beyond
    u_post = (s_post**2 - g.s_end**2) / (2.0 * g.base_radius1)
    out = np.stack([parting(s_pre, u_pre), parting(s_post, u_post)])
    return np.minimum(out, NO_FLANK_SEPARATION)


def hertz_log_term(mesh: MeshStiffness, s: np.ndarray, pair_force: np.ndarray) -> np.ndarray:
    """``ln(64 rho1 rho2 / a^2) - 1`` of :func:`hertz_width_factor` at contact
    positions ``s`` under ``pair_force`` (N) on the full width; rho1 = s and
    rho2 = |T1 T2| - s are the involutes' radii of curvature."""
    g, mat = mesh.geometry, mesh.material
    rho1 = s
    rho2 = g.line_of_action_length - s
    reduced = rho1 * rho2 / (rho1 + rho2)
    e_c = mat.youngs_modulus / (2.0 * (1.0 - mat.poisson_ratio**2))
    line_load = np.maximum(pair_force, 1e-9) / g.contact_width
    half_width_sq = 4.0 * line_load * reduced / (math.pi * e_c)
    return np.log(64.0 * rho1 * rho2 / half_width_sq) - 1.0


def tooth_contact(
    mesh: MeshStiffness,
    mesh_force: float,
    spall: SpallFault | None = None,
    tooth_errors: ToothErrors | None = None,
    points_per_period: int = POINTS_PER_PERIOD,
    faults: FaultConfig | None = None,
) -> ToothContact:
    """The per-tooth data of ``mesh`` with a spall on a driver (pinion) or a
    driven (gear) tooth, as ``spall.gear`` says (``None`` or inactive: none; a
    spalled gear tooth is a driven row, met once per gear revolution, as the
    element counts the driven teeth), manufacturing errors (``None``: an ideal pair) and the
    tooth faults of ``faults`` (root crack, chip, missing tooth, on a driver
    ("pinion") or a driven ("gear") tooth: :func:`tooth_fault_row`).

    ``mesh_force`` (N): the nominal mesh force T / r_b1; each pair's nominal
    share of it (its healthy stiffness over the mesh's) sets the Hertz log term.
    """
    g = mesh.geometry
    z1, z2 = g.teeth1, g.teeth2
    s, driver, driven, hertz = _healthy_rows(mesh, points_per_period)
    rows = [driver]
    driver_map = np.zeros((z1, 3))
    driven_map = np.zeros((z2, 3))
    driven_rows = [driven]
    if spall is not None and spall.active:
        on_gear = spall.gear == "gear"
        teeth, spalled_rows, spalled_map = (z2, driven_rows, driven_map) if on_gear else (
            z1, rows, driver_map)  # fmt: skip
        if not 0 <= spall.tooth < teeth:
            raise ValueError(f"spall.tooth = {spall.tooth} not in [0, {teeth}) ({spall.gear})")
        spalled_rows.append(spalled_row(mesh, spall, points_per_period))
        spalled_map[spall.tooth, 0] = len(spalled_rows) - 1
    tooth_faults = faults if faults is not None else FaultConfig()
    for which, tooth in _faulty_teeth(tooth_faults):
        if which == "pinion":
            if not 0 <= tooth < z1:
                raise ValueError(f"tooth fault on pinion tooth {tooth}, not in [0, {z1})")
            base = rows[int(driver_map[tooth, 0])]
            rows.append(tooth_fault_row(mesh, base, which, tooth, tooth_faults, points_per_period))
            driver_map[tooth, 0] = len(rows) - 1
        else:
            if not 0 <= tooth < z2:
                raise ValueError(f"tooth fault on gear tooth {tooth}, not in [0, {z2})")
            base = driven_rows[int(driven_map[tooth, 0])]
            driven_rows.append(
                tooth_fault_row(mesh, base, which, tooth, tooth_faults, points_per_period)
            )
            driven_map[tooth, 0] = len(driven_rows) - 1
    errors = tooth_errors
    if errors is not None:
        if errors.pinion_pitch.size != z1 or errors.gear_pitch.size != z2:
            raise ValueError(
                f"tooth_errors has {errors.pinion_pitch.size} + {errors.gear_pitch.size} "
                f"pitch deviations, the pair has {z1} + {z2} teeth"
            )
        driver_map[:, 1] = errors.pinion_pitch
        driven_map[:, 1] = errors.gear_pitch
    # the corner contact outside the path of contact, for the teeth next to one
    # that cannot carry over part of its engagement (corner_separation)
    for table, rows_of in ((driver_map, rows), (driven_map, driven_rows)):
        lost = [t for t in range(table.shape[0])
                if np.any(rows_of[int(table[t, 0])][1] >= _LOSES_CONTACT)]  # fmt: skip
        for t in lost:
            for neighbour in (t - 1, t + 1):
                table[neighbour % table.shape[0], 2] = 1.0
    # each pair's nominal share of the mesh force, from the healthy load sharing
    k = 1.0 / (driver[0] + driven[0] + hertz)
    x = np.arange(s.size) / points_per_period
    partner = np.zeros_like(k)
    for shift in (-1, 1):
        xs = x + shift
        ok = (xs >= 0.0) & (xs < g.contact_ratio)
        partner[ok] += np.interp(xs[ok], x, k)
    share = mesh_force * k / (k + partner)
    log_term = hertz_log_term(mesh, s, share)
    return ToothContact(
        teeth_driver=z1, teeth_driven=z2, contact_ratio=g.contact_ratio,
        points_per_period=points_per_period,
        driver_rows=np.stack(rows), driven_rows=np.stack(driven_rows),
        driver_teeth=driver_map, driven_teeth=driven_map,
        hertz=np.concatenate([np.stack([hertz, log_term]),
                              corner_separation(mesh, points_per_period)]),
        driver_eccentricity=0.0 if errors is None else errors.pinion_eccentricity,
        driver_eccentricity_phase=0.0 if errors is None else errors.pinion_eccentricity_phase,
        driven_eccentricity=0.0 if errors is None else errors.gear_eccentricity,
        driven_eccentricity_phase=0.0 if errors is None else errors.gear_eccentricity_phase,
    )  # fmt: skip
