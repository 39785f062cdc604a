"""Per-pair tooth contact (issue 10): contact loss in a spall, re-contact impacts,
the loaded width and its Hertz law, manufacturing errors, clean mesh channels.

Paper's default case (1500 rpm, 20 N m, 25/53 teeth); the spall of the
contact-loss tests sits in mid-flank (from 1 mm below the pitch circle, 1 mm
long: engagement 0.51 .. 0.87 mesh periods, from the end of double contact,
0.69, into single contact), so that the pair lands on the pocket's tipward
edge of its own tooth before it leaves the band.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator, MeshStiffness
from gearbox_sim_ros.model.elements.gear_mesh import mesh_pair
from gearbox_sim_ros.model.manufacturing import ToothErrors
from gearbox_sim_ros.model.stiffness import hertz_compliance, spall_pocket
from gearbox_sim_ros.model.tooth_contact import (
    POINTS_PER_PERIOD,
    engagement_positions,
    spalled_row,
    tooth_contact,
)

MID_FLANK = dict(length=1e-3, depth=1e-3, position=-1e-3, position_reference="pitch")  # 1 mm below
# the pitch circle, read radially as before issue 10's reading of L
Z1, Z2 = 25, 53
MESH_PERIOD = 1.0 / 625.0  # s, 1500 rpm x 25 teeth

#: the paper's perfect gearbox, noise-free: these tests set every deviation themselves
#: (the default gearbox draws ISO 1328 errors and has sensor noise)
PAPER = GearboxConfig().paper_ideal()


def _engagement(chunk) -> np.ndarray:
    """Mesh periods since pinion tooth 0 came into contact, per sample (mod z1)."""
    angle = chunk.phases[:, 0] + chunk.states[:, 2]  # pinion: sense +1
    return np.mod(angle * Z1 / (2 * np.pi), Z1)


@pytest.fixture(scope="module")
def healthy():
    sim = GearboxSimulator(PAPER, warmup=0.02)
    return sim, sim.run(0.05, record_states=True)


@pytest.fixture(scope="module")
def full_width():
    config = PAPER.with_spall(width=50e-3, **MID_FLANK)
    sim = GearboxSimulator(config, warmup=0.02)
    return sim, sim.run(0.05, record_states=True)


def _band(config: GearboxConfig) -> tuple[float, float]:
    """Engagement (mesh periods) over which the pinion contact lies on the pocket."""
    mesh = MeshStiffness.from_config(config)
    pocket = spall_pocket(mesh.geometry, config.fault.spall)
    s = engagement_positions(mesh, POINTS_PER_PERIOD)
    r = mesh.geometry.pinion_radius(s)
    x = np.arange(s.size) / POINTS_PER_PERIOD
    inside = (r >= pocket.r_low) & (r <= pocket.r_high)
    return float(x[inside].min()), float(x[inside].max())


def test_full_width_spall_loses_contact_over_its_band_and_recontacts_with_an_impact(
    healthy, full_width
):
    """A spall as wide as the face leaves no flank in its band: the gear's flank
    rolls off the pocket's rootward edge, spans the pocket (it cannot reach a
    floor 1 mm deep across a 1 mm long pocket: it bridges it at ~15 um, see
    tooth_contact.bridged_separation), and lands on the tipward edge with an
    impact. Measured: no force on 19 of the 29 samples in the band, the whole
    mesh out of contact on 5 of 13 in single contact, the landing 2.6 times the
    healthy mesh's largest force and the housing 14 times the healthy peak."""
    sim, chunk = full_width
    lo, hi = _band(sim.config)
    assert 0.45 < lo < 0.688 < hi < 0.9  # into single contact (epsilon = 1.688)
    x = _engagement(chunk)
    pairs = sim.mesh_pair_forces(chunk)
    in_band = (x > lo) & (x < hi)
    assert in_band.sum() >= 20
    assert np.mean(pairs[in_band, 0] == 0.0) > 0.5  # apart over most of the band
    # the tooth carries its share before the band
    before = (x > lo - 0.2) & (x < lo - 0.05)
    assert np.all(pairs[before, 0] > 100.0)
    # in single contact with the flank gone the whole mesh comes apart
    single = (x > 0.7) & (x < hi)
    assert single.sum() >= 5 and np.sum(pairs[single].sum(axis=1) == 0.0) >= 3
    # it lands on the tipward edge within the band, an impact: beyond twice the
    # healthy mesh's largest force, and the housing rings with it
    _, reference = healthy
    landing = in_band & (x > 0.5 * (lo + hi)) & (pairs[:, 0] > 2.0 * reference.mesh_force.max())
    assert landing.sum() >= 1
    assert chunk.mesh_force.max() > 2.0 * reference.mesh_force.max()
    assert np.abs(chunk.accel[:, 0]).max() > 10.0 * np.abs(reference.accel[:, 0]).max()


def test_partial_width_spall_carries_load_on_the_rest_of_the_face_by_the_line_contact_law():
    """Across its band a 20 mm spall of the 50 mm face leaves b - w = 30 mm loaded;
    the pair's stiffness there is the two teeth's compliances in series with the
    Hertz compliance on 30 mm by the load-dependent line-contact law (Puttock &
    Thwaite 1969), evaluated here from the approach formula itself."""
    config = PAPER.with_spall(width=20e-3, **MID_FLANK)
    mesh = MeshStiffness.from_config(config)
    g, mat = mesh.geometry, mesh.material
    force = 20.0 / g.base_radius1  # single contact: the pair carries the mesh force
    contact = tooth_contact(mesh, force, config.fault.spall)
    tables = contact.kernel_tables()
    lo, hi = _band(config)
    b, w = g.contact_width, 20e-3
    e_c = mat.youngs_modulus / (2 * (1 - mat.poisson_ratio**2))

    def approach_per_force(s: float, width: float) -> float:
        rho1, rho2 = s, g.line_of_action_length - s
        line = force / width
        a = 2.0 * math.sqrt(line * (rho1 * rho2 / (rho1 + rho2)) / (math.pi * e_c))
        return (math.log(8 * rho1 / a) + math.log(8 * rho2 / a) - 1.0) / (math.pi * e_c * width)

    pocket = spall_pocket(g, config.fault.spall)
    for x in np.linspace(lo + 0.01, hi - 0.01, 5):
        s = g.s_start + x * g.base_radius1 * g.mesh_angle
        terms = mesh.compliances(s, pocket)
        teeth = sum(v for k, v in terms.items() if k != "hertz")[0]
        hertz = hertz_compliance(mat.youngs_modulus, mat.poisson_ratio, b)
        hertz *= approach_per_force(s, b - w) / approach_per_force(s, b)
        delta = 1e-5
        angle = x * 2 * np.pi / Z1  # pinion tooth 0, pair j = 0, gear tooth 0
        f, k, tooth, _, _ = mesh_pair(0, delta, 0.0, angle, angle * Z1 / Z2, *tables, float(Z1),
                                float(Z2), float(POINTS_PER_PERIOD),
                                0.0, 0.0)  # fmt: skip
        assert tooth == 0
        assert k == pytest.approx(1.0 / (teeth + float(hertz)), rel=2e-3)
        assert f == pytest.approx(k * delta, rel=1e-12)
        # and the linear law on 30 mm would be softer: the load-dependent one is used
        linear = 1.0 / (teeth + float(hertz_compliance(mat.youngs_modulus,
                                                       mat.poisson_ratio, b - w)))  # fmt: skip
        assert k > linear
        # (the difference is in the contact term; the slice model's narrowed teeth
        # dominate the pair, so compare the two contact laws themselves)
        linear_hertz = float(hertz_compliance(mat.youngs_modulus, mat.poisson_ratio, b - w))
        assert float(hertz) < 0.98 * linear_hertz  # 0.968 measured
    # in the simulation the spalled tooth keeps carrying load across its band
    sim = GearboxSimulator(config, warmup=0.02)
    chunk = sim.run(0.045, record_states=True)
    x = _engagement(chunk)
    pairs = sim.mesh_pair_forces(chunk)
    in_band = (x > lo) & (x < hi)
    assert in_band.sum() >= 20 and np.all(pairs[in_band, 0] > 100.0)
    assert chunk.mesh_force.mean() == pytest.approx(force, rel=5e-3)


def test_published_mesh_channels_do_not_ring(full_width):
    """The mesh channels are window means, not the accelerometers' FIR: at the
    contact loss and the impact of a full-width spall no stiffness sample leaves
    the stiffness table's range and no force sample is negative (the FIR gave
    -2.8e7 N/m and -587 N)."""
    sim, chunk = full_width
    table = sim.stiffness_table
    assert chunk.mesh_stiffness.min() >= table.min - 1.0  # N/m: rounding of the mean
    assert chunk.mesh_stiffness.max() <= table.max + 1.0
    assert chunk.mesh_force.min() >= 0.0
    # a window mean of the pairs' own stiffness: it does reach down to the loss
    assert chunk.mesh_stiffness.min() < 0.5 * table.max


def _pitch_events(d: np.ndarray, fs: float) -> np.ndarray:
    """Start times (s) of the bursts where |d| exceeds half its peak."""
    idx = np.nonzero(np.abs(d) > 0.5 * np.abs(d).max())[0]
    return idx[np.r_[True, np.diff(idx) > 3 * MESH_PERIOD * fs]] / fs


@pytest.mark.parametrize("gear, revolution, duration", [
    ("pinion", 1.0 / 25.0, 0.12), ("gear", Z2 / Z1 / 25.0, 0.19),
])  # fmt: skip
def test_a_single_pitch_error_gives_one_impulse_per_revolution_of_its_gear(
    gear, revolution, duration
):
    """5 um on one tooth (about an ISO 1328 grade-6 single pitch deviation): the
    difference to the ideal pair is one burst per revolution of that gear,
    holding nearly all of its energy within -1 .. +3 mesh periods."""
    ideal = ToothErrors.ideal(Z1, Z2)
    pitch = {"pinion": ideal.pinion_pitch.copy(), "gear": ideal.gear_pitch.copy()}
    pitch[gear][7] = 5e-6
    errors = ToothErrors(pitch["pinion"], pitch["gear"])
    runs = [GearboxSimulator(PAPER, warmup=0.02, tooth_errors=e).run(duration)
            for e in (ideal, errors)]  # fmt: skip
    d = runs[1].mesh_force - runs[0].mesh_force
    fs = runs[0].sample_rate
    events = _pitch_events(d, fs)
    assert len(events) == math.floor(duration / revolution) or len(events) == math.ceil(
        duration / revolution
    )
    assert len(events) >= 2
    np.testing.assert_allclose(np.diff(events), revolution, atol=MESH_PERIOD)
    window = np.zeros(d.size, bool)
    for t in events:
        i = round(t * fs)
        window[max(0, i - round(MESH_PERIOD * fs)) : i + round(3 * MESH_PERIOD * fs)] = True
    assert (d[window] ** 2).sum() > 0.95 * (d**2).sum()


def test_eccentricity_gives_the_shaft_rate_line_of_its_amplitude():
    """Closed form: far below the mesh's resonance the gears turn to follow a
    rotating offset E cos(theta - phase) on the line of action, so the
    transmission error carries E at each gear's shaft rate, at the gear's
    eccentricity phase (the filter's delay taken out)."""
    errors = dataclass_errors = ToothErrors(
        np.zeros(Z1), np.zeros(Z2), pinion_eccentricity=20e-6,
        pinion_eccentricity_phase=0.3, gear_eccentricity=30e-6, gear_eccentricity_phase=-1.0,
    )  # fmt: skip
    sim = GearboxSimulator(PAPER, warmup=0.05, tooth_errors=errors)
    chunk = sim.run(0.17, record_states=True)
    assert sim.tooth_errors is dataclass_errors
    delay = sim.filter_delay
    th1 = np.unwrap(chunk.phases[:, 0]) - 2 * np.pi * 25.0 * delay
    th2 = np.unwrap(chunk.phases[:, 1]) - 2 * np.pi * 25.0 * Z1 / Z2 * delay
    columns = [np.ones_like(th1), np.cos(th1), np.sin(th1), np.cos(th2), np.sin(th2)]
    for k in range(1, 9):  # the mesh harmonics, so they leak nothing into the fit
        columns += [np.cos(k * Z1 * th1), np.sin(k * Z1 * th1)]
    c, *_ = np.linalg.lstsq(np.column_stack(columns), chunk.transmission_error, rcond=None)
    assert math.hypot(c[1], c[2]) == pytest.approx(20e-6, rel=0.01)
    assert math.atan2(c[2], c[1]) == pytest.approx(0.3, abs=0.01)
    assert math.hypot(c[3], c[4]) == pytest.approx(30e-6, rel=0.01)
    assert math.atan2(c[4], c[3]) == pytest.approx(-1.0, abs=0.01)
    # the mesh force stays that of the torque: the errors are followed, not fought
    assert chunk.mesh_force.mean() == pytest.approx(20.0 / sim.geometry.base_radius1, rel=1e-3)


def test_tooth_errors_and_faults_change_live_without_recompiling():
    sim = GearboxSimulator(PAPER, warmup=0.01)
    path = sim.kernel_path
    start = sim.checkpoint()
    ideal = sim.advance(512)
    sim.restore(start)
    pitch = np.zeros(Z1)
    pitch[8] = 5e-6  # teeth 6 .. 12 engage in these 10 ms (0.25 rev)
    sim.set_tooth_errors(ToothErrors(pitch, np.zeros(Z2)))
    spall = PAPER.with_spall(width=50e-3, tooth=10, **MID_FLANK).fault.spall
    sim.update(spall=spall)
    faulty = sim.advance(512)
    assert sim.kernel_path == path
    assert np.abs(faulty.mesh_force - ideal.mesh_force).max() > 100.0
    with pytest.raises(ValueError, match="pitch deviations"):
        sim.set_tooth_errors(ToothErrors(np.zeros(Z1 + 1), np.zeros(Z2)))
    assert sim.tooth_errors is not None and sim.tooth_errors.pinion_pitch.size == Z1


def test_spalled_row_is_the_pocket_seen_by_the_flank():
    """The tooth curve rows: a partial spall narrows the loaded width over its
    band only; a full-width one is bridged by the gear's flank: the lesser of its
    floor d_s and the parting of the profiles at its edges."""
    partial = PAPER.with_spall(width=20e-3, **MID_FLANK)
    full = PAPER.with_spall(width=50e-3, **MID_FLANK)
    mesh = MeshStiffness.from_config(partial)
    lo, hi = _band(partial)
    x = np.arange(engagement_positions(mesh, POINTS_PER_PERIOD).size) / POINTS_PER_PERIOD
    band = (x >= lo) & (x <= hi)
    row = spalled_row(mesh, partial.fault.spall, POINTS_PER_PERIOD)
    np.testing.assert_array_equal(row[2, band], 0.6)
    np.testing.assert_array_equal(row[2, ~band], 1.0)
    np.testing.assert_array_equal(row[1], 0.0)
    # full width: the gear's flank bridges the pocket, the separation rising from
    # the edges as u^2 / (2 R) (u the profile length to the nearer edge, Johnson
    # 1985 section 4.1), to ~15 um in its middle, far short of the 1 mm floor
    row = spalled_row(mesh, full.fault.spall, POINTS_PER_PERIOD)
    np.testing.assert_array_equal(row[1, ~band], 0.0)
    np.testing.assert_array_equal(row[2], 1.0)
    assert np.all(row[1, band] > 0.0) and np.all(np.isfinite(row[0]))
    g = mesh.geometry
    middle = int(np.flatnonzero(band)[np.argmax(row[1, band])])
    s = engagement_positions(mesh, POINTS_PER_PERIOD)[middle]
    reduced = s * (g.line_of_action_length - s) / g.line_of_action_length
    half = 0.5e-3  # the middle of a 1 mm long pocket, to within a grid step
    assert row[1, middle] == pytest.approx(half**2 / (2.0 * reduced), rel=0.1)
    assert 10e-6 < row[1, middle] < 20e-6
    # a shallow pocket is a floor: the gear's flank reaches it before the edges
    shallow = PAPER.with_spall(width=50e-3, **{**MID_FLANK, "depth": 5e-6})
    row = spalled_row(mesh, shallow.fault.spall, POINTS_PER_PERIOD)
    assert row[1, band].max() == 5e-6 and np.sum(row[1, band] == 5e-6) > 10


def test_a_rattling_mesh_is_caught_by_the_coast_flanks_at_the_backlash():
    """At 18304 rpm and 0.1 N m the realistic gearbox rattles: its 3 um pitch
    errors and 9 um runout dwarf the 8 nm static deflection, and the drive
    flanks are apart almost all the time. The gear runs ahead until its coast
    flanks meet the pinion's at the backlash (0.139 mm) and is thrown back; it
    used to fly on to the divergence guard's 1 mm. Measured: drive flanks apart
    on 99 % of the samples, the transmission error beyond -0.9 of the backlash
    on 20 %, its least -157 um (the coast flanks deflect 18 um at impact)."""
    config = GearboxConfig().with_operating(speed_rpm=18304.0, load_torque=0.1)
    backlash = config.gears.backlash
    chunk = GearboxSimulator(config, warmup=0.05).run(0.2)
    te = chunk.transmission_error
    assert np.mean(chunk.mesh_force <= 0.0) > 0.9
    assert np.mean(te < -0.9 * backlash) > 0.05
    assert te.min() > -backlash - 25e-6
