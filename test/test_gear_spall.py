"""A spall on a tooth of the studied pair's *gear* (the driven wheel; issue 9 item 10).

The paper's test rig has its spall (2 x 10 x 1 mm) on the second pair's gear.
Here: its band on the gear's own profile (checked against the involute drawn
point by point), its stiffness over one gear revolution (the spalled tooth's
pair and nothing else, once per gear revolution, at the gear angles where that
tooth meets the band), its per-tooth row for the mesh element, the range
checks on the gear's geometry, and on the paper's ideal gearbox the impulses
once per gear revolution (the envelope line at the gear's shaft rate).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from gearbox_sim_ros import analysis
from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator, MeshStiffness
from gearbox_sim_ros.model.config import ConfigError, SpallFault, validate
from gearbox_sim_ros.model.stiffness import spall_pocket
from gearbox_sim_ros.model.tooth_contact import (
    POINTS_PER_PERIOD,
    engagement_positions,
    tooth_contact,
)

Z1, Z2 = 25, 53
#: the paper's spall sizes and L, on gear tooth 40
GEAR_SPALL = dict(length=2e-3, width=20e-3, depth=1e-3, position=1.8e-3, gear="gear", tooth=40)
PAPER = GearboxConfig().paper_ideal()
DURATION = 2.0  # s, of the simulated runs


def _involute_arc_radius(base: float, root: float, arc: float) -> float:
    """Radius (m) ``arc`` up the involute from the root circle, found by walking
    the involute point by point (x, y) = r_b (cos t + t sin t, sin t - t cos t):
    independent of the closed form the model uses (valid for a root circle above
    the base circle, as on the 53-tooth gear)."""
    t0 = math.sqrt((root / base) ** 2 - 1.0)
    t = np.linspace(t0, t0 + 0.5, 400_001)
    x = base * (np.cos(t) + t * np.sin(t))
    y = base * (np.sin(t) - t * np.cos(t))
    walked = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    i = int(np.searchsorted(walked, arc))
    return float(np.hypot(x[i], y[i]))


@pytest.fixture(scope="module")
def mesh() -> MeshStiffness:
    return MeshStiffness.from_config(PAPER)


@pytest.fixture(scope="module")
def spall() -> SpallFault:
    return PAPER.with_spall(**GEAR_SPALL).fault.spall


def test_the_band_lies_on_the_gears_own_profile(mesh, spall):
    g = mesh.geometry
    assert g.root_radius2 > g.base_radius2  # the gear's involute starts at its root
    pocket = spall_pocket(g, spall)
    assert pocket.gear == "gear"
    low = _involute_arc_radius(g.base_radius2, g.root_radius2, 1.8e-3)
    high = _involute_arc_radius(g.base_radius2, g.root_radius2, 3.8e-3)
    assert pocket.r_low == pytest.approx(low, abs=2e-8)
    assert pocket.r_high == pytest.approx(high, abs=2e-8)
    # in the gear's dedendum, on its active profile (which starts where the
    # pinion's tip reaches it, the end of contact)
    assert g.gear_radius(g.s_end) < pocket.r_low < pocket.r_high < g.pitch_radius2
    # the same spall on the pinion sits elsewhere: its own profile
    on_pinion = spall_pocket(g, dataclasses.replace(spall, gear="pinion", tooth=0))
    assert on_pinion.r_high < g.pitch_radius1 < pocket.r_low


def test_active_start_is_read_on_the_gears_active_profile(mesh, spall):
    g = mesh.geometry
    moved = dataclasses.replace(spall, position=0.2e-3, position_reference="active_start")
    pocket = spall_pocket(g, moved)
    start = math.hypot(g.base_radius2, g.line_of_action_length - g.s_end)
    start_arc = 0.5 * g.base_radius2 * ((start / g.base_radius2) ** 2
                                        - (g.root_radius2 / g.base_radius2) ** 2)  # fmt: skip
    low = _involute_arc_radius(g.base_radius2, g.root_radius2, start_arc + 0.2e-3)
    assert pocket.r_low == pytest.approx(low, abs=2e-8)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"tooth": 53}, "fault.spall.tooth = 53 is out of range: allowed 0 <= value <= 52 "
                        "(gear teeth - 1)"),
        ({"position": 7.2e-3}, "fault.spall.position = 0.0072 is out of range: allowed 0 <= "
                               "value <= 0.007149 m (along the gear's profile from the root"),
        ({"length": 6e-3}, "fault.spall.length = 0.006 is out of range: allowed 0 <= value "
                           "<= 0.005349 m"),
        ({"depth": 5e-3}, "fault.spall.depth = 0.005 is out of range: allowed < 0.004772 m, "
                          "the gear tooth's thickness"),
        ({"gear": "wheel"}, "fault.spall.gear = 'wheel' is not allowed"),
    ],
)
def test_bad_gear_spalls_are_refused_against_the_gears_geometry(change, message):
    config = dataclasses.replace(
        PAPER, fault=dataclasses.replace(
            PAPER.fault, spall=SpallFault(**{**GEAR_SPALL, **change})
        ),
    )  # fmt: skip
    with pytest.raises(ConfigError) as error:
        validate(config)
    text = str(error.value)
    assert "\n" not in text
    assert text.startswith(message)
    # the pinion's 25 teeth are no limit for a gear tooth
    validate(PAPER.with_spall(**{**GEAR_SPALL, "tooth": 52}))


def test_gear_table_drops_over_the_band_once_per_gear_revolution(mesh, spall):
    """Over one gear revolution (53 mesh periods) only gear tooth 40's pair
    changes, at the gear angles, computed here from the geometry, where its
    contact radius lies on the pocket's band (to 60 % of itself: 30 of 50 mm
    carry load, slice model) or above it (the pocket's section loss, less than
    5 %); every other point equals the healthy table exactly."""
    g = mesh.geometry
    p = 200
    faulty = mesh.gear_table(spall, p)
    healthy = mesh.gear_table(SpallFault(gear="gear"), p)
    n = Z2 * p
    assert faulty.stiffness.size == n
    # where gear tooth 40 is in contact, from the gear angle: x mesh periods into
    # its engagement, s = s_start + x p_b along the line of action
    theta2 = np.arange(n) * 2.0 * np.pi / n
    x = np.mod(theta2 * Z2 / (2.0 * np.pi) - spall.tooth, Z2)
    in_contact = x < g.contact_ratio
    s = g.s_start + x * g.base_pitch
    r2 = np.hypot(g.base_radius2, g.line_of_action_length - s)
    low = _involute_arc_radius(g.base_radius2, g.root_radius2, 1.8e-3)
    high = _involute_arc_radius(g.base_radius2, g.root_radius2, 3.8e-3)
    band = in_contact & (r2 >= low + 1e-9) & (r2 <= high - 1e-9)
    above = in_contact & (r2 > high + 1e-9)
    untouched = ~in_contact | (r2 < low - 1e-9)
    assert band.sum() > 30
    ratio = faulty.tooth_stiffness[spall.tooth] / np.where(
        healthy.tooth_stiffness[spall.tooth] > 0, healthy.tooth_stiffness[spall.tooth], 1.0
    )
    np.testing.assert_allclose(ratio[band], 0.6, rtol=1e-9)
    assert np.all((ratio[above] < 1.0) & (ratio[above] > 0.95))
    np.testing.assert_array_equal(faulty.stiffness[untouched], healthy.stiffness[untouched])
    others = np.delete(np.arange(Z2), spall.tooth)
    np.testing.assert_array_equal(faulty.tooth_stiffness[others], healthy.tooth_stiffness[others])
    # one dip per gear revolution: the changed points are one run of angles
    changed = np.flatnonzero(faulty.stiffness != healthy.stiffness)
    assert np.all(np.diff(changed) == 1)
    assert faulty.min < 0.75 * healthy.min  # the band reaches single contact
    # the pinion revolution's table cannot hold it, and says why
    with pytest.raises(ValueError, match="on the gear"):
        mesh.table(spall)


def test_the_spalled_gear_tooth_is_a_driven_row_of_the_mesh_element(mesh, spall):
    """The element reads the gear spall from the gear's tooth map: one new driven
    row for tooth 40, the driver rows healthy; in series with the healthy pinion
    row it gives the pair's tooth compliances of the stiffness model."""
    g = mesh.geometry
    contact = tooth_contact(mesh, 20.0 / g.base_radius1, spall)
    healthy = tooth_contact(mesh, 20.0 / g.base_radius1, None)
    assert contact.driver_rows.shape[0] == 1
    np.testing.assert_array_equal(contact.driver_rows, healthy.driver_rows)
    np.testing.assert_array_equal(contact.driver_teeth, healthy.driver_teeth)
    assert contact.driven_rows.shape[0] == 2
    assert contact.driven_teeth[spall.tooth, 0] == 1
    assert np.all(np.delete(contact.driven_teeth[:, 0], spall.tooth) == 0)
    s = engagement_positions(mesh, POINTS_PER_PERIOD)
    pocket = spall_pocket(g, spall)
    r2 = g.gear_radius(s)
    band = (r2 >= pocket.r_low) & (r2 <= pocket.r_high)
    row = contact.driven_rows[1]
    np.testing.assert_allclose(row[2, band], 0.6, rtol=1e-12)
    np.testing.assert_array_equal(row[2, ~band], 1.0)
    terms = mesh.compliances(s, pocket)
    teeth = sum(v for k, v in terms.items() if k != "hertz")
    np.testing.assert_allclose(contact.driver_rows[0, 0] + row[0], teeth, rtol=1e-12)
    # below the band (the gear's root side, met last) the row is the healthy one
    below = r2 < pocket.r_low
    assert below.sum() > 10
    np.testing.assert_array_equal(row[:, below], healthy.driven_rows[0][:, below])


def test_a_full_width_gear_spall_is_bridged_on_the_gears_profile(mesh, spall):
    """As wide as the face: no width is left in the band, the pinion's flank
    bridges the pocket (separation rising from 0 at each edge, well short of
    the 1 mm floor) and the neighbours of the gear tooth get their corner contact."""
    wide = dataclasses.replace(spall, width=50e-3)
    contact = tooth_contact(mesh, 20.0 / mesh.geometry.base_radius1, wide)
    row = contact.driven_rows[1]
    s = engagement_positions(mesh, POINTS_PER_PERIOD)
    pocket = spall_pocket(mesh.geometry, wide)
    r2 = mesh.geometry.gear_radius(s)
    band = (r2 >= pocket.r_low) & (r2 <= pocket.r_high)
    assert np.all(row[2] == 1.0)  # the floor carries the whole face
    assert 5e-6 < row[1, band].max() < 1e-4 and row[1, ~band].max() == 0.0
    assert contact.driven_teeth[39, 2] == 1.0 and contact.driven_teeth[41, 2] == 1.0


@pytest.fixture(scope="module")
def runs():
    """The paper's ideal gearbox (1500 rpm, 20 N m), healthy and with the gear spall,
    over the same 2 s (23.6 gear revolutions) from the same steady start: long
    enough for the envelope spectrum (0.5 Hz bins) to part f_r1 = 25 Hz from
    2 f_r2 = 23.58 Hz."""
    out = {}
    for key, config in (("healthy", PAPER), ("gear", PAPER.with_spall(**GEAR_SPALL)),
                        ("pinion", PAPER.with_spall(**{**GEAR_SPALL, "gear": "pinion",
                                                       "tooth": 0}))):  # fmt: skip
        sim = GearboxSimulator(config, warmup=0.05)
        out[key] = (sim, sim.run(DURATION, record_states=True))
    return out


def test_the_mesh_stiffness_dips_once_per_gear_revolution_while_the_tooth_meets_the_band(runs):
    """The published mesh stiffness of the spalled run falls below the healthy
    run's by more than 10 % only while gear tooth 40's contact is on the band
    (from the gear's nominal angle, delayed as the anti-alias filter delays every
    channel, and the gear's profile), once per gear revolution: the dips are
    1/f_r2 = 84.8 ms apart. Measured: 40 % down where the band is met in single
    contact (engagement 0.91 .. 1.0 mesh periods), 18-22 % in double contact (to
    1.62), and no contact at all for 3 samples as the next pair enters at 1.0
    (it meets a mesh deflected 1/0.6 times more than the healthy one)."""
    sim, chunk = runs["gear"]
    _, reference = runs["healthy"]
    d = sim.description
    g = MeshStiffness.from_config(sim.config).geometry
    f_r2 = sim.characteristic_frequencies()["f_r2"]
    theta2 = chunk.phases[:, d.phase_index("shaft2")] - 2.0 * np.pi * f_r2 * sim.filter_delay
    x = np.mod(theta2 * Z2 / (2.0 * np.pi) - 40, Z2)  # engagement of gear tooth 40
    pocket = spall_pocket(g, sim.config.fault.spall)

    def engagement(radius: float) -> float:  # where tooth 40's contact is at that gear radius
        s = g.line_of_action_length - math.sqrt(radius**2 - g.base_radius2**2)
        return (s - g.s_start) / g.base_pitch

    enter, leave = engagement(pocket.r_high), engagement(pocket.r_low)
    assert 0.688 < enter < 1.0 < leave < g.contact_ratio  # from single into double contact
    step = Z2 * f_r2 / chunk.sample_rate  # engagement per sample
    near = (x > enter - 2 * step) & (x < leave + 2 * step)  # the filter blurs an edge
    drop = 1.0 - chunk.mesh_stiffness / reference.mesh_stiffness
    dipped = drop > 0.10
    assert dipped.sum() > 200
    assert np.all(near[dipped])  # never elsewhere
    single = (x > enter + 2 * step) & (x < 1.0 - 2 * step)
    assert single.sum() > 15
    np.testing.assert_allclose(drop[single], 0.4, atol=0.02)
    double = (x > 1.1) & (x < leave - 2 * step)
    assert np.all((drop[double] > 0.15) & (drop[double] < 0.25))
    # once per gear revolution
    t = np.flatnonzero(dipped) / chunk.sample_rate
    starts = t[np.concatenate([[True], np.diff(t) > 0.01])]
    assert abs(starts.size - DURATION * f_r2) <= 1.0
    np.testing.assert_allclose(np.diff(starts), 1.0 / f_r2, atol=2.0 / chunk.sample_rate)


def _envelope_lines(chunk, f_r1: float, f_r2: float) -> dict[str, float]:
    fs = chunk.sample_rate
    x = chunk.accel[:, 0]
    f, a = analysis.envelope_spectrum(x, fs, band=None, squared=False)
    tol = fs / x.size
    return {name: float(analysis.amplitude_at(f, a, v, tol))
            for name, v in (("f_r1", f_r1), ("f_r2", f_r2))}  # fmt: skip


def test_the_gear_spall_raises_the_envelope_line_at_the_gears_shaft_rate(runs):
    """Impulses every 1/f_r2 (the gear's 11.79 Hz): the envelope line at f_r2
    rises far above the healthy gearbox's, and above the line at f_r1 (25 Hz,
    not a harmonic of f_r2); the same spall on the pinion does the opposite
    (its line is at f_r1). Measured (sensor1_x, 2 s): the f_r2 line 1.56e-4 ->
    1.36e-2 m/s^2 (+38.8 dB), 22 times the gear spall's f_r1 line; the pinion
    spall's f_r1 line 0.199 m/s^2, 400 times its f_r2 line (in single contact on
    the pinion, mostly in double contact on the gear: the pinion's is the
    stronger line)."""
    sim, _ = runs["healthy"]
    freqs = sim.characteristic_frequencies()
    lines = {k: _envelope_lines(chunk, freqs["f_r1"], freqs["f_r2"])
             for k, (_, chunk) in runs.items()}  # fmt: skip
    healthy, gear, pinion = lines["healthy"], lines["gear"], lines["pinion"]
    assert gear["f_r2"] > 30.0 * healthy["f_r2"]  # 29.5 dB at least
    assert gear["f_r2"] > 10.0 * gear["f_r1"]
    assert pinion["f_r1"] > 100.0 * pinion["f_r2"]


def test_the_live_parameters_move_the_spall_to_the_gear_with_its_tooth_range():
    from gearbox_sim_ros.live_parameters import LIVE_PARAMETERS, apply_live_values

    sizes = {"spall_length_mm": 2.0, "spall_width_mm": 10.0, "spall_depth_mm": 1.0}
    # set together, the tooth's range is the gear's (52), not the pinion's (24)
    moved = apply_live_values(PAPER, {**sizes, "spall_gear": "gear", "spall_tooth": 40})
    assert (moved.fault.spall.gear, moved.fault.spall.tooth) == ("gear", 40)
    assert LIVE_PARAMETERS["spall_tooth"].limit(moved).high == 52
    with pytest.raises(ConfigError, match=r"^spall_tooth = 40 is out of range: allowed 0 <= "
                                          r"value <= 24$"):  # fmt: skip
        apply_live_values(PAPER, {**sizes, "spall_tooth": 40})
    with pytest.raises(ConfigError, match=r"^spall_gear = 'wheel' is not allowed"):
        apply_live_values(PAPER, {"spall_gear": "wheel"})


def test_tvms_gives_the_gear_spalls_table_over_one_gear_revolution(capsys):
    import json

    from gearbox_sim_ros import cli

    argv = ["tvms", "--json", "--spall-gear", "gear", "--spall-tooth", "40",
            "--spall-length-mm", "2", "--spall-width-mm", "20",
            "--spall-depth-mm", "1"]  # fmt: skip
    assert cli.main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["points"] == Z2 * 200 and result["over"] == "gear revolution"
    table = MeshStiffness.from_config(PAPER).gear_table(
        PAPER.with_spall(**{**GEAR_SPALL, "width": 20e-3}).fault.spall
    )
    assert result["min_stiffness"] == pytest.approx(table.min, rel=1e-12)


@pytest.mark.parametrize("model", ["slice", "section"])
def test_tooth_curves_of_a_spalled_gear_tooth_in_series_equal_the_pair(mesh, spall, model):
    """The per-tooth curves (the spalled gear tooth with a root crack too, the
    pinion tooth over the width the spall leaves under the slice model, the
    contact over that width) in series give the pair stiffness of the stiffness
    model with the pocket on the gear."""
    from gearbox_sim_ros.model.config import FaultConfig, ToothCrackFault
    from gearbox_sim_ros.model.stiffness import hertz_compliance

    g = mesh.geometry
    s = np.linspace(g.s_start, g.s_end, 300)
    on_gear = dataclasses.replace(spall, model=model)
    crack = ToothCrackFault(gear="gear", tooth=40, depth=1e-3)
    faults = FaultConfig(spall=on_gear, tooth_crack=crack)
    pocket = spall_pocket(g, on_gear)
    width = mesh.spall_loaded_width(s, pocket)
    driven = mesh.tooth_curve(s, "gear", 40, faults)
    driver = mesh.tooth_curve(s, "pinion", 3, faults,
                              loaded_width=width if model == "slice" else None)  # fmt: skip
    mat = PAPER.material
    total = driver.compliance + driven.compliance + hertz_compliance(
        mat.youngs_modulus, mat.poisson_ratio, width
    )
    np.testing.assert_allclose(1 / total, mesh.pair_stiffness(s, pocket, crack=crack), rtol=1e-12)
    assert (width < g.contact_width).sum() > 20  # the spall was met
    # a pinion tooth of the same number is not the spalled one
    np.testing.assert_array_equal(
        mesh.tooth_curve(s, "pinion", 40 % Z1, faults).compliance,
        mesh.tooth_curve(s, "pinion", 40 % Z1).compliance,
    )


def test_a_crack_on_the_spalled_gear_tooth_keeps_the_spalls_terms(mesh, spall):
    from gearbox_sim_ros.model.config import FaultConfig, ToothCrackFault

    crack = ToothCrackFault(gear="gear", tooth=40, depth=1e-3)
    faults = FaultConfig(spall=spall, tooth_crack=crack)
    contact = tooth_contact(mesh, 20.0 / mesh.geometry.base_radius1, spall, faults=faults)
    spalled_only = tooth_contact(mesh, 20.0 / mesh.geometry.base_radius1, spall)
    assert contact.driven_rows.shape[0] == 3 and contact.driven_teeth[40, 0] == 2
    row, spalled_row = contact.driven_rows[2], spalled_only.driven_rows[1]
    np.testing.assert_array_equal(row[2], spalled_row[2])  # the spall's loaded width
    assert np.all(row[0] > spalled_row[0])  # and the crack's extra compliance on top
