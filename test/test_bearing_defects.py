"""Bearing local defects (elements/ball_bearing.py): the envelope signatures the
bearing-diagnostics literature expects, the cage slip, zero width, and that the
default step resolves a ball entering a defect.

Signatures (Randall & Antoni 2011, "Rolling element bearing diagnostics -- A
tutorial", MSSP 25, sections 2 and 3): the squared envelope of the signal,
band-passed in the band the kurtogram picks, has lines at BPFO and its
harmonics for an outer-race defect (fixed in the load zone), at BPFI with
sidebands at +-f_r for an inner-race defect (it turns through the load zone
once per shaft turn), and at 2 BSF with sidebands at +-FTF for a ball defect
(the ball turns through the load zone with the cage). Each is checked with the
project's own analysis (analysis.kurtogram, analysis.spectra) on sensor1_x, 1 s
of the paper's gearbox at 1500 rpm and 20 N m with the defect on bearing 1.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearbox_sim_ros.analysis.kurtogram import select_band_by_kurtosis
from gearbox_sim_ros.analysis.spectra import amplitude_at, envelope_spectrum
from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator, drivetrain, numerics
from gearbox_sim_ros.model.assemble import kernel_for
from gearbox_sim_ros.model.config import ConfigError
from gearbox_sim_ros.model.elements.ball_bearing import slip_offset, slip_walk
from gearbox_sim_ros.model.geometry import characteristic_frequencies

DURATION = 1.0
WIDTH = 1e-3  # m
DEPTH = 0.1e-3  # m: the ball drops r_b - sqrt(r_b^2 - (w/2)^2) = 31.6 um of it
# the paper's ideal gearbox without noise: these tests isolate the bearing law (the
# realistic default's tooth impacts at 20 N m are the atlas's subject, not theirs)
BASE = GearboxConfig().paper_ideal()
FS = BASE.signal.sample_rate
FREQ = characteristic_frequencies(BASE)
F_R, BPFO, BPFI = FREQ["f_r1"], FREQ["shaft1_bpfo"], FREQ["shaft1_bpfi"]
FTF, BSF = FREQ["shaft1_ftf"], FREQ["shaft1_bsf"]


def _defect(kind: str, **values) -> GearboxConfig:
    return BASE.with_bearing_defect(kind=kind, width=WIDTH, depth=DEPTH, **values)


def _signal(config: GearboxConfig) -> np.ndarray:
    return GearboxSimulator(config).run(DURATION).accel[:, 0]


@pytest.fixture(scope="module")
def runs() -> dict[str, np.ndarray]:
    return {
        "healthy": _signal(BASE),
        "outer": _signal(_defect("outer")),
        "outer_no_slip": _signal(_defect("outer", slip=0.0)),
        "inner": _signal(_defect("inner")),
        "ball": _signal(_defect("ball")),
    }


def _envelope(x: np.ndarray, band: tuple[float, float] | None = None):
    """Squared-envelope spectrum in ``band``, by default the kurtogram's of ``x``."""
    if band is None:
        band = select_band_by_kurtosis(x, FS, max_frequency=0.4 * FS)
    return envelope_spectrum(x, FS, band=band)


def _prominence(freqs: np.ndarray, amp: np.ndarray, f: float) -> float:
    """The line at ``f`` (+-1 Hz) over the median of the envelope spectrum, 5-500 Hz."""
    floor = np.median(amp[(freqs > 5.0) & (freqs < 500.0)])
    return float(amplitude_at(freqs, amp, f, tol_hz=1.0)) / floor


def test_characteristic_frequencies_are_the_issues():
    # physics.md section 10: 6205 on shaft 1 at 1500 rpm
    assert BPFO == pytest.approx(89.6, abs=0.05)
    assert BPFI == pytest.approx(135.4, abs=0.05)
    assert FTF == pytest.approx(9.96, abs=0.01)
    assert BSF == pytest.approx(58.9, abs=0.05)


def test_outer_race_defect_peaks_at_bpfo_and_its_harmonics(runs):
    freqs, amp = _envelope(runs["outer"])
    band = (5.0 < freqs) & (freqs < 500.0)
    # the strongest lines are harmonics of BPFO ...
    strongest = freqs[band][np.argsort(amp[band])[::-1][:4]]
    orders = strongest / BPFO
    assert np.all(np.abs(orders - np.round(orders)) * BPFO < 1.5), strongest
    # ... and BPFO and its first harmonics stand far out of the floor
    for k in (1, 2, 3, 4):
        assert _prominence(freqs, amp, k * BPFO) > 20.0, k
    # where the healthy gearbox, in the same band, has next to nothing
    band_edges = select_band_by_kurtosis(runs["outer"], FS, max_frequency=0.4 * FS)
    h_freqs, h_amp = _envelope(runs["healthy"], band_edges)
    assert amplitude_at(freqs, amp, BPFO, 1.0) > 100.0 * amplitude_at(h_freqs, h_amp, BPFO, 1.0)


def test_inner_race_defect_peaks_at_bpfi_with_shaft_sidebands(runs):
    freqs, amp = _envelope(runs["inner"])
    assert _prominence(freqs, amp, BPFI) > 8.0
    for sideband in (BPFI - F_R, BPFI + F_R):
        assert _prominence(freqs, amp, sideband) > 8.0, sideband
    # the modulation itself: the shaft line; and no line at BPFO
    assert _prominence(freqs, amp, F_R) > 8.0
    assert _prominence(freqs, amp, BPFO) < 3.0


def test_ball_defect_peaks_at_twice_bsf_with_cage_sidebands(runs):
    freqs, amp = _envelope(runs["ball"])
    line = _prominence(freqs, amp, 2.0 * BSF)
    assert line > 5.0
    for sideband in (2.0 * BSF - FTF, 2.0 * BSF + FTF):
        assert _prominence(freqs, amp, sideband) > 5.0, sideband
    # the cage line (the defective ball's turn through the load zone); BPFO and
    # BPFI only catch the skirts of the sidebands 2 BSF - 3 FTF and 2 BSF + 2 FTF
    assert _prominence(freqs, amp, FTF) > 5.0
    assert line > 2.0 * max(_prominence(freqs, amp, BPFO), _prominence(freqs, amp, BPFI))


def test_slip_smears_the_higher_harmonics_more(runs):
    """Random slip makes the impact times a random walk (intervals varying by the
    slip sigma): the phase of harmonic k diffuses at (2 pi k)^2 sigma^2 BPFO rad^2/s,
    so its line becomes a Lorentzian of half-width gamma_k = pi k^2 sigma^2 BPFO
    (Hz), k^2 times wider than the fundamental's (Randall & Antoni 2011, section
    2.2). Measured as the share of the power within +-2 Hz of k BPFO out of
    +-10 Hz: 1 for every harmonic without slip; with the default 1 % slip close to
    1 for the first harmonics and, for harmonics 5-8, the Lorentzian's share
    atan(2/gamma_k)/atan(10/gamma_k) (mean ~0.71; within 0.15, one 1 s record)."""
    band = select_band_by_kurtosis(runs["outer_no_slip"], FS, max_frequency=0.4 * FS)
    freqs, sharp = _envelope(runs["outer_no_slip"], band)
    _, smeared = _envelope(runs["outer"], band)

    def share(amp: np.ndarray, f: float) -> float:
        near, around = np.abs(freqs - f) <= 2.0, np.abs(freqs - f) <= 10.0
        return float((amp[near] ** 2).sum() / (amp[around] ** 2).sum())

    sigma = _defect("outer").fault.bearing.slip
    assert sigma == 0.01
    for k in range(1, 9):
        assert share(sharp, k * BPFO) > 0.95, k
    assert min(share(smeared, k * BPFO) for k in (1, 2)) > 0.9
    high = (5, 6, 7, 8)
    gamma = [np.pi * k**2 * sigma**2 * BPFO for k in high]
    expected = np.mean([np.arctan(2.0 / g) / np.arctan(10.0 / g) for g in gamma])
    measured = np.mean([share(smeared, k * BPFO) for k in high])
    assert measured == pytest.approx(expected, abs=0.15)
    assert measured < 0.85


def test_slip_walk_gives_the_configured_spread_of_ball_passes():
    """The kernel's slip law, read over one period of its walk: the intervals between
    successive balls passing a fixed point vary by ``slip`` (standard deviation over
    mean), the walk is seeded, and ``slip`` 0 is the nominal cage."""
    balls, turns, slip = 9, 64, 0.01
    table = slip_walk(balls, np.random.default_rng(5), turns)
    assert np.array_equal(table, slip_walk(balls, np.random.default_rng(5), turns))
    assert not np.array_equal(table, slip_walk(balls, np.random.default_rng(6), turns))
    # cage angle (in ball spacings) on a fine grid of the walk's phase
    phase = np.linspace(0.0, 2.0 * np.pi, 200 * balls * turns, endpoint=False)
    spacing = 2.0 * np.pi / balls
    nominal = phase / (2.0 * np.pi) * balls * turns
    angle = nominal + np.array([slip_offset(table, p, slip) for p in phase]) / spacing
    passes = np.flatnonzero(np.diff(np.floor(angle)) > 0)
    intervals = np.diff(phase[passes])
    assert np.std(intervals) / np.mean(intervals) == pytest.approx(slip, rel=0.1)
    assert slip_offset(table, 1.234, 0.0) == 0.0


def test_zero_width_is_the_healthy_gearbox_exactly(runs):
    for values in ({"width": 0.0}, {"depth": 0.0}):
        config = BASE.with_bearing_defect(kind="outer", **{"width": WIDTH, "depth": DEPTH,
                                                           **values})  # fmt: skip
        assert not config.fault.bearing.active
        assert np.array_equal(_signal(config), runs["healthy"])


def test_default_step_resolves_a_ball_entering_the_defect(runs):
    """Issue 11 item 8: the line at BPFO at the default step is within 2 % of the
    same run at a quarter of that step (same band: the fine run's kurtogram's)."""
    config = _defect("outer")
    sim = GearboxSimulator(config)
    omega = numerics.stiffest_mode(drivetrain.describe_config(config))
    fine_target = omega / (FS * 4 * sim.steps_per_sample)
    fine = GearboxSimulator(config.replace(
        numerics=dataclasses.replace(config.numerics, radians_per_step=fine_target)))
    assert fine.time_step == pytest.approx(sim.time_step / 4.0, rel=1e-12)
    x_fine = fine.run(DURATION).accel[:, 0]
    band = select_band_by_kurtosis(x_fine, FS, max_frequency=0.4 * FS)
    lines = [amplitude_at(*_envelope(x, band), BPFO, 1.0) for x in (runs["outer"], x_fine)]
    assert lines[0] == pytest.approx(lines[1], rel=0.02)


def test_defect_changes_between_chunks_without_recompiling():
    """A topology has two kernels, with and without the defect law (both warmed by
    the set-up); a defect set between chunks moves to the first, changing it
    again keeps it, and a healthy bearing goes back to the second."""
    sim = GearboxSimulator(BASE)
    healthy = sim.kernel_path
    sim.advance(512)
    sim.update(bearing=_defect("inner").fault.bearing)
    chunk = sim.advance(512)
    with_law = sim.kernel_path
    assert with_law != healthy
    assert with_law == kernel_for(sim.description, True, sim.config.numerics.event_substeps).path
    assert sim.config.fault.bearing.kind == "inner"
    assert np.all(np.isfinite(chunk.accel))
    sim.update(bearing=_defect("outer").fault.bearing)
    sim.advance(512)
    assert sim.kernel_path == with_law
    sim.update(bearing=BASE.fault.bearing)
    sim.advance(512)
    assert sim.kernel_path == healthy


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({"kind": "race"},
         "fault.bearing.kind = 'race' is not allowed: allowed values are none, outer"),
        ({"bearing": 3}, "fault.bearing.bearing = 3 is out of range: allowed 1 <= value <= 2"),
        ({"width": 0.02}, "fault.bearing.width = 0.02 is out of range: allowed 0 <= value"),
        ({"slip": 0.2}, "fault.bearing.slip = 0.2 is out of range: allowed 0 <= value <= 0.05"),
    ],
)
def test_bad_defects_are_rejected_naming_the_parameter(values, message):
    with pytest.raises(ConfigError, match=message.replace(".", r"\.").replace("+", r"\+")):
        BASE.with_bearing_defect(**values)


def test_ball_loads_drop_only_for_the_balls_over_the_defect():
    """The diagnostics apply the integrator's law with the defect: with no slip, a ball
    over the outer-race defect carries less than the healthy law gives for the same
    state, every other ball exactly the same."""
    config = _defect("outer", slip=0.0)
    sim = GearboxSimulator(config)
    chunk = sim.advance(2048, record_states=True)
    loads = sim.ball_loads(chunk, include_damping=False)[:, 0, :]
    bearing = sim.description.element("bearing1")
    healthy_law = dataclasses.replace(bearing, defect=dataclasses.replace(bearing.defect,
                                                                          depth=0.0))  # fmt: skip
    relative = np.stack([chunk.states[:, sim.description.layout.index("race1", q)]
                         - chunk.states[:, sim.description.layout.index("housing1", q)]
                         for q in ("x", "y")], axis=1)  # fmt: skip
    n = sim.description.layout.n_dof
    velocity = np.stack([chunk.states[:, n + sim.description.layout.index("race1", q)]
                         - chunk.states[:, n + sim.description.layout.index("housing1", q)]
                         for q in ("x", "y")], axis=1)  # fmt: skip
    cage = sim.cage_angles(chunk)[:, 0]
    reference = healthy_law.loads(np.hstack([relative, velocity]), cage, include_damping=False)
    ball_angle = cage[:, None] + 2.0 * np.pi * np.arange(bearing.balls) / bearing.balls
    arc = 0.5 * (config.bearing.pitch_diameter + config.bearing.ball_diameter) * np.angle(
        np.exp(1j * (ball_angle - bearing.defect.angle)))
    over = np.abs(arc) < 0.5 * WIDTH
    assert over.any() and (~over).any()
    assert np.array_equal(loads[~over], reference[~over])
    loaded = over & (reference > 0.0)
    assert loaded.any()
    assert np.all(loads[loaded] < reference[loaded])
