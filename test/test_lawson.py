"""Lawson's scheme: the sensor resonators' mounts solved exactly (issue 14 item 2).

``numerics.scheme: lawson`` integrates the linear coupling of each resonator to
its housing exactly and the rest with RK4 in the frame that coupling turns
(Lawson 1967, the integrating-factor RK4). The tests check the exact part
against scipy's matrix exponential, the step the scheme chooses, that it
converges to the same signal as plain RK4, that its default step is converged
on what detectors look at (the table the README gives), and that it is as
seamless across chunks and checkpoints as RK4.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm

from gearbox_sim_ros.convergence import TOLERANCE, convergence_table, with_radians_per_step
from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator, numerics
from gearbox_sim_ros.model.drivetrain import describe


def _scheme(config: GearboxConfig, scheme: str) -> GearboxConfig:
    return config.with_numerics(scheme=scheme)


def _quiet(config: GearboxConfig, sample_rate: float | None = None) -> GearboxConfig:
    signal = dataclasses.replace(config.signal, noise_std=0.0)
    if sample_rate is not None:
        signal = dataclasses.replace(signal, sample_rate=sample_rate)
    return config.replace(signal=signal).with_bearing_defect(slip=0.0)


LAWSON = _scheme(GearboxConfig(), "lawson")


def test_exact_blocks_are_the_four_resonator_coordinates():
    d = describe(LAWSON)
    blocks = d.exact_blocks()
    assert [(name, q) for name, q, _, _ in blocks] == [
        ("sensor1_mount", "x"), ("sensor1_mount", "y"),
        ("sensor2_mount", "x"), ("sensor2_mount", "y"),
    ]  # fmt: skip
    names = d.layout.names()
    for _, q, anchor, pendant in blocks:
        assert names[anchor].startswith("housing") and names[anchor].endswith(q)
        assert names[pendant].startswith("sensor") and names[pendant].endswith(q)
    assert describe(GearboxConfig()).exact == ()


def test_an_element_that_is_not_a_pendant_spring_is_refused():
    d = describe(GearboxConfig())
    with pytest.raises(ValueError, match="foundation1.*between two bodies"):
        dataclasses.replace(d, exact=("foundation1",))
    with pytest.raises(ValueError, match="no element named"):
        dataclasses.replace(d, exact=("nothing",))


@pytest.mark.parametrize("dt", [1 / 76800, 1 / 51200, 1e-4])
def test_propagators_are_the_exponential_of_the_blocks_operator(dt):
    d = describe(LAWSON)
    blocks = numerics.exact_propagators(d, dt, substeps=3)
    assert blocks.shape == (4, 5, 4, 4)
    for operator, e_half, e_full, sub_half, sub_full in blocks:
        for mine, t in ((e_half, 0.5 * dt), (e_full, dt), (sub_half, dt / 6), (sub_full, dt / 3)):
            reference = expm(operator * t)
            scale = np.abs(reference).max(axis=1, keepdims=True)  # per row: units differ
            np.testing.assert_allclose(mine / scale, reference / scale, rtol=0, atol=1e-11)
    # the operator is the mount alone: housing (anchor) and resonator (pendant)
    mount = d.element("sensor1_mount").parameters()
    m_h, m_s = d.layout.inertias()[[d.exact_blocks()[0][2], d.exact_blocks()[0][3]]]
    operator = blocks[0, 0]
    assert operator[3, 1] == pytest.approx(-mount["stiffness"] / m_s)
    assert operator[2, 1] == pytest.approx(mount["stiffness"] / m_h)
    assert operator[3, 3] == pytest.approx(-mount["damping"] / m_s)


def test_the_step_follows_the_stiffest_mode_of_the_rest():
    full = describe(GearboxConfig())
    lawson = describe(LAWSON)
    resonators = numerics.stiffest_mode(full) / (2 * np.pi)
    rest = numerics.stiffest_mode(lawson) / (2 * np.pi)
    assert 15.5e3 < resonators < 16.5e3  # the resonators set RK4's step
    assert 5.0e3 < rest < 8.0e3  # Lawson's: the mesh mode (physics.md section 7: 6.2 kHz)
    assert GearboxSimulator(GearboxConfig(), warmup=0.0).sampling.model_rate == 102400.0
    # at 51.2 kHz the output floor (1.2 fs) sets the rate; at 25.6 kHz the mesh mode
    sampling = GearboxSimulator(LAWSON, warmup=0.0).sampling
    assert (sampling.model_rate, sampling.up, sampling.down) == (76800.0, 2, 3)
    low = GearboxSimulator(_quiet(LAWSON, 25600.0), warmup=0.0).sampling
    assert (low.model_rate, low.up, low.down) == (51200.0, 1, 2)


def test_lawson_and_rk4_reach_the_same_signal_when_both_are_converged():
    """Two schemes at 16 steps per 25.6 kHz sample: the same ODE, the same answer."""
    runs = {}
    for scheme in ("rk4", "lawson"):
        base = _quiet(_scheme(GearboxConfig(), scheme), 25600.0)
        coarse = GearboxSimulator(base, warmup=0.0)
        target = numerics.stiffest_mode(coarse.description) * coarse.time_step
        fine = with_radians_per_step(base, target * coarse.sampling.model_rate / 409600.0)
        sim = GearboxSimulator(fine, warmup=0.0)
        assert sim.sampling.model_rate == 409600.0
        runs[scheme] = sim.run(0.05)
    for name in ("accel", "mesh_force"):
        a = np.asarray(getattr(runs["rk4"], name))
        b = np.asarray(getattr(runs["lawson"], name))
        a, b = a - a.mean(axis=0), b - b.mean(axis=0)
        error = np.sqrt(np.mean((a - b) ** 2, axis=0)) / np.sqrt(np.mean(a**2, axis=0))
        assert np.all(error < 1e-4), (name, error)  # measured: 1.3e-6


@pytest.mark.parametrize("scheme", ["rk4", "lawson"])
def test_default_step_is_converged_on_what_detectors_look_at(scheme):
    """The README's convergence table (0.4 s runs, realistic default, noise and
    cage slip off): for both schemes' default steps, with the contact events
    taken again in 3 sub-steps, every figure within 2 % of a quarter step
    (measured: RK4 0.32 %, the spall's impulse peak; Lawson 0.43 %, the
    crack's; without the sub-steps Lawson's crack peak was 2.4 % off)."""
    rows, steps = convergence_table(_scheme(GearboxConfig(), scheme), 0.4)
    assert steps["quarter"] == pytest.approx(steps["default"] / 4, rel=1e-12)
    assert {r.case for r in rows} == {"healthy", "spall (paper)", "crack 60 deg",
                                      "outer race (bearing 1)"}  # fmt: skip
    worst = max(rows, key=lambda r: r.deviation)
    assert worst.deviation <= TOLERANCE, vars(worst)


def test_lawson_runs_join_across_chunks_and_checkpoints_bit_for_bit():
    config = LAWSON.with_spall(length=2e-3, width=20e-3, depth=1e-3)
    whole = GearboxSimulator(config, warmup=0.0)
    start = whole.checkpoint()
    one = whole.advance(3001)
    pieces = GearboxSimulator(config, warmup=0.0)
    parts = [pieces.advance(n) for n in (1000, 1, 2000)]
    np.testing.assert_array_equal(np.concatenate([p.accel for p in parts]), one.accel)
    np.testing.assert_array_equal(np.concatenate([p.mesh_force for p in parts]), one.mesh_force)
    whole.restore(start)
    whole.advance(1500)
    middle = whole.checkpoint()
    rest = whole.advance(1501)
    whole.restore(middle)
    np.testing.assert_array_equal(whole.advance(1501).accel, rest.accel)
    np.testing.assert_array_equal(rest.accel, one.accel[1500:])


def test_a_scheme_from_a_file_is_checked_and_used(tmp_path):
    from gearbox_sim_ros.model.config import ConfigError, load_config

    path = tmp_path / "gearbox.yaml"
    path.write_text("numerics:\n  scheme: lawson\n")
    assert load_config(path).numerics.scheme == "lawson"
    path.write_text("numerics:\n  scheme: euler\n")
    with pytest.raises(ConfigError, match=r"numerics\.scheme = 'euler' is not allowed: "
                                          r"allowed values are rk4, lawson"):  # fmt: skip
        load_config(path)
