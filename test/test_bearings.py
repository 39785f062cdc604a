"""Ball loads recomputed from recorded states (model/bearings.py, elements/ball_bearing.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator, bearings
from gearbox_sim_ros.model.description import GRAVITY
from gearbox_sim_ros.model.shaft import shaft_bending_stiffness


def _static(config: GearboxConfig):
    """A simulator and a state at rest in static equilibrium: no warm-up, one sample
    at 1 rpm."""
    sim = GearboxSimulator(config.with_operating(speed_rpm=1.0), warmup=0.0)
    return sim, sim.advance(1, record_states=True).states


def _bearing(sim: GearboxSimulator, name: str):
    return sim.description.element(name)


def test_static_ball_loads_sum_to_the_housing_reaction():
    config = GearboxConfig()
    sim, state = _static(config)
    layout = sim.description.layout
    loads = bearings.ball_loads(state, layout, _bearing(sim, "bearing1"), np.zeros(1),
                                include_damping=False)  # fmt: skip
    total = bearings.resultant(loads, np.zeros(1))[0]
    sup = config.support
    for axis, weight in (("x", (sup.housing_mass + sup.resonator_mass) * GRAVITY), ("y", 0.0)):
        housing = layout.index("housing1", axis)
        # at rest the housing carries: its ground spring + its own and the sensor's weight
        expected = sup.housing_stiffness * state[0, housing] + weight
        assert total["xy".index(axis)] == pytest.approx(expected, rel=1e-6, abs=1e-6)
    # and it carries something: the mesh force and the weights (order of 500 N)
    assert np.hypot(*total) > 100.0


def test_static_ball_loads_sum_to_the_shaft_force_on_the_inner_race():
    config = GearboxConfig()
    sim, states = _static(config)
    layout = sim.description.layout
    state = states[0]
    loads = bearings.ball_loads(state[None], layout, _bearing(sim, "bearing1"), np.zeros(1),
                                include_damping=False)  # fmt: skip
    total = bearings.resultant(loads, np.zeros(1))[0]
    k_shaft = shaft_bending_stiffness(
        config.material.youngs_modulus, config.shaft.diameter, config.shaft.span
    )
    race_mass = config.support.inner_race_mass
    px, py = layout.index("pinion", "x"), layout.index("pinion", "y")
    rx, ry = layout.index("race1", "x"), layout.index("race1", "y")
    expected_x = k_shaft * (state[px] - state[rx]) - race_mass * GRAVITY
    expected_y = k_shaft * (state[py] - state[ry])
    assert total[0] == pytest.approx(expected_x, rel=1e-6)
    assert total[1] == pytest.approx(expected_y, rel=1e-6)


def test_only_balls_inside_the_load_zone_carry_load():
    config = GearboxConfig()
    sim, state = _static(config)
    layout = sim.description.layout
    bearing = _bearing(sim, "bearing1")
    cage = np.array([0.3])
    loads = bearings.ball_loads(state, layout, bearing, cage, include_damping=False)[0]
    delta, _ = bearings.ball_deflections(state, layout, bearing, cage)
    assert np.all(loads[delta[0] <= 0] == 0.0)
    assert np.all(loads[delta[0] > 0] > 0.0)
    # clearance: a radial play leaves some balls unloaded under a one-sided load
    assert 0 < np.count_nonzero(loads) < config.bearing.balls
    expected = config.bearing.contact_stiffness * delta[0][delta[0] > 0] ** 1.5
    np.testing.assert_allclose(loads[delta[0] > 0], expected, rtol=1e-12)


def test_dynamic_ball_loads_balance_the_housing_equation_of_motion():
    """The ball loads the diagnostics compute are the force the integrator applied:
    on the last recorded row they close the housing's equation of motion."""
    config = GearboxConfig()
    sim = GearboxSimulator(config, warmup=0.1)
    chunk = sim.run(0.05, record_states=True)
    layout = sim.description.layout
    n = layout.n_dof
    cage1 = sim.cage_angles(chunk)[:, 0]
    ours = sim.ball_loads(chunk)[:, 0, :]
    y = chunk.states[-1]
    acc = sim.derivative(y)[n:]
    sup = config.support
    total = bearings.resultant(ours[-1:], cage1[-1:])[0]
    for axis in (0, 1):
        h = layout.index("housing1", "xy"[axis])
        r = layout.index("sensor1", "xy"[axis])
        spring_sensor = sup.resonator_stiffness * (y[r] - y[h]) + sup.resonator_damping * (
            y[n + r] - y[n + h]
        )
        expected = (
            sup.housing_mass * (acc[h] + (GRAVITY if axis == 0 else 0.0))
            + sup.housing_stiffness * y[h]
            + sup.housing_damping * y[n + h]
            - spring_sensor
        )
        assert total[axis] == pytest.approx(expected, rel=1e-6)


def test_hertzian_load_without_damping_differs_only_by_the_damping_term():
    config = GearboxConfig()
    sim = GearboxSimulator(config, warmup=0.1)
    chunk = sim.run(0.02, record_states=True)
    layout = sim.description.layout
    bearing = _bearing(sim, "bearing2")
    cage = sim.cage_angles(chunk)[:, 1]
    hertz = bearings.ball_loads(chunk.states, layout, bearing, cage, include_damping=False)
    full = bearings.ball_loads(chunk.states, layout, bearing, cage)
    delta, rate = bearings.ball_deflections(chunk.states, layout, bearing, cage)
    on = delta > 0
    np.testing.assert_allclose(
        np.maximum(hertz + np.where(on, config.bearing.contact_damping * rate, 0.0), 0.0), full,
        rtol=1e-9, atol=1e-9,
    )  # fmt: skip
    assert math.isclose(hertz.max(), full.max(), rel_tol=0.2)
    assert hertz.max() > 10.0
