"""Steps in which a contact opens or closes, taken again in sub-steps (issue 14 item 1).

The kernel compares the contact pattern its four RK4 stages see
(model/assemble.py, "Contact events"); a step whose stages disagree is taken
again as ``numerics.event_substeps`` sub-steps. These tests pin what the
README claims of it: which steps it takes again, that it is what makes a
cracked gearbox's fault impulse converge over 1 s, and that the sub-steps
follow a speed that changes within the step.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gearbox_sim_ros.convergence import TOLERANCE, with_radians_per_step
from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model.config import ConfigError
from gearbox_sim_ros.model.geometry import characteristic_frequencies
from gearbox_sim_ros.model.numerics import stiffest_mode
from gearbox_sim_ros.model.profiles import run_up


def _quiet(config: GearboxConfig) -> GearboxConfig:
    """Noise and cage slip off, as the convergence table has them."""
    config = config.replace(signal=dataclasses.replace(config.signal, noise_std=0.0))
    return config.with_bearing_defect(slip=0.0)


def _at_fraction_of_step(config: GearboxConfig, fraction: float) -> GearboxConfig:
    coarse = GearboxSimulator(config, warmup=0.0)
    return with_radians_per_step(config, stiffest_mode(coarse.description) * coarse.time_step
                                 * fraction)  # fmt: skip


def test_the_perfect_gearbox_takes_again_only_the_steps_where_a_pair_enters_or_leaves():
    """The paper's perfect gearbox never loses contact: the only events are the
    four corners of each pair's engagement (its entry ramp's start and end, its
    exit ramp's start and end; the entering pair's force starts with the first),
    so at most four steps per mesh period are taken again (fewer where two fall
    in one step), and none with the refinement off."""
    config = _quiet(GearboxConfig().paper_ideal())
    refined = GearboxSimulator(config)
    start = refined.refined_steps
    refined.run(0.5)
    per_period = (refined.refined_steps - start) / (
        0.5 * characteristic_frequencies(refined.config)["gmf"]
    )
    assert 3.0 <= per_period <= 4.0, per_period  # measured: 3.64
    plain = GearboxSimulator(config.with_numerics(event_substeps=1))
    plain.run(0.5)
    assert plain.refined_steps == 0


def test_the_realistic_gearbox_loses_contact_and_takes_more_steps_again():
    """The realistic default's teeth lose contact at 20 N m (ISO 1328 errors): more
    events than the perfect gearbox's, yet a small part of all the steps."""
    sims = {}
    for name, config in (("ideal", GearboxConfig().paper_ideal()), ("realistic", GearboxConfig())):
        sim = GearboxSimulator(_quiet(config))
        start = sim.refined_steps
        sim.run(0.5)
        sims[name] = (sim.refined_steps - start) * sim.time_step / 0.5  # fraction of steps
    assert sims["realistic"] > 1.5 * sims["ideal"], sims  # measured: 4.8 % against 2.2 %
    assert sims["realistic"] < 0.1, sims


def test_the_crack_impulse_converges_over_one_second_only_with_the_events_refined():
    """README (convergence row): over 1 s the crack's impulse peak (max |cracked -
    healthy| from the same start, per accelerometer) at the default step is
    within 2 % of a quarter step on every channel with the events refined
    (measured 0.41 %), 7.7 % off on sensor2_x without (the refined quarter step
    the reference of both)."""
    base = _quiet(GearboxConfig())

    def peaks(config: GearboxConfig) -> np.ndarray:
        sim = GearboxSimulator(config)
        start = sim.checkpoint()
        healthy = sim.run(1.0).accel
        sim.restore(start)
        sim.reconfigure(config.with_crack(angle_deg=60.0))
        return np.max(np.abs(sim.run(1.0).accel - healthy), axis=0)

    reference = peaks(_at_fraction_of_step(base, 0.25))
    refined = np.max(np.abs(peaks(base) / reference - 1.0))
    plain = np.max(np.abs(peaks(base.with_numerics(event_substeps=1)) / reference - 1.0))
    assert refined <= TOLERANCE, refined
    assert plain > 3 * TOLERANCE, plain


def test_sub_steps_follow_a_speed_that_changes_within_the_step():
    """Under a run-up the sub-steps take the phases and the operating point at their
    own instants: the refined run is closer to a run at an eighth of the step than
    the plain one (a sub-step at the step's phases would be further)."""
    config = _quiet(GearboxConfig())
    profile = run_up(600.0, 1800.0, 0.3, load_torque=20.0)
    runs = {}
    for name, c in (("refined", config), ("plain", config.with_numerics(event_substeps=1)),
                    ("fine", _at_fraction_of_step(config, 0.125))):  # fmt: skip
        sim = GearboxSimulator(c, warmup=0.0)
        sim.set_profile(profile)
        runs[name] = sim.run(0.3).accel
    error = {name: float(np.sqrt(np.mean((runs[name] - runs["fine"]) ** 2)))
             for name in ("refined", "plain")}  # fmt: skip
    assert error["refined"] < 0.7 * error["plain"], error


def test_event_substeps_out_of_range_is_refused_with_its_range():
    with pytest.raises(ConfigError, match=r"event_substeps.*0.*1 <= value <= 64"):
        GearboxConfig().with_numerics(event_substeps=0)
