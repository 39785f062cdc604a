"""Property over the whole accepted space (issue 8 item 4).

300 configurations drawn from the declared ranges of every live quantity
(speed, load, spall length/width/depth/position/tooth, crack angle and phase,
noise) and of the sample rate. Each one either runs, with every published
sample finite and the run within the divergence guard's bounds, or is
refused before anything runs with a one-line ConfigError naming the parameter.
Drawn derandomized (the same 300 every time); a failure prints the
configuration (hypothesis shows the drawn values, the note the whole set).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import HealthCheck, event, given, note, settings
from hypothesis import strategies as st

from gearbox_sim_ros.model import ConfigError, GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model.config import (
    CrackFault,
    FaultConfig,
    OperatingPoint,
    SignalConfig,
    SpallFault,
)
from gearbox_sim_ros.model.simulator import configuration_text


def _declared(owner: type, name: str) -> tuple[float, float]:
    limit = next(f for f in dataclasses.fields(owner) if f.name == name).metadata["limit"]
    return limit.low, limit.high


def _uniform(owner: type, name: str) -> st.SearchStrategy[float]:
    low, high = _declared(owner, name)
    return st.floats(low, high, allow_nan=False)


def _integer(owner: type, name: str) -> st.SearchStrategy[int]:
    low, high = _declared(owner, name)
    return st.integers(int(low), int(high))


def _or_typical(strategy: st.SearchStrategy, *typical: float) -> st.SearchStrategy:
    """The declared range (a quarter of the draws) or values where the paper's
    gearbox lives, so that runs are not drowned by rejections (a draw from the
    whole declared range of tooth, width and position is mostly impossible
    for this gearbox)."""
    usual = st.sampled_from(typical)
    return st.sampled_from([strategy, usual, usual, usual]).flatmap(lambda chosen: chosen)


CONFIGURATIONS = st.builds(
    dict,
    speed_rpm=_or_typical(_uniform(OperatingPoint, "speed_rpm"), 300.0, 1500.0, 6000.0),
    load_torque=_or_typical(_uniform(OperatingPoint, "load_torque"), 5.0, 20.0, 200.0),
    spall_length=_or_typical(_uniform(SpallFault, "length"), 0.0, 1e-3, 2e-3),
    spall_width=_or_typical(_uniform(SpallFault, "width"), 0.0, 20e-3, 50e-3),
    spall_depth=_or_typical(_uniform(SpallFault, "depth"), 0.0, 0.5e-3, 1e-3),
    spall_position=_or_typical(_uniform(SpallFault, "position"), -2e-3, 0.0, 1.8e-3),
    spall_tooth=_or_typical(_integer(SpallFault, "tooth"), 0, 7, 24),
    crack_angle=_or_typical(_uniform(CrackFault, "angle_deg"), 0.0, 30.0, 90.0),
    crack_initial=_uniform(CrackFault, "initial_angle_deg"),
    noise_std=_or_typical(_uniform(SignalConfig, "noise_std"), 0.0, 0.1),
    sample_rate=_or_typical(_uniform(SignalConfig, "sample_rate"), 1000.0, 10000.0, 51200.0),
)


def _config(values: dict) -> GearboxConfig:
    fault = FaultConfig(
        spall=SpallFault(
            length=values["spall_length"], width=values["spall_width"],
            depth=values["spall_depth"], position=values["spall_position"],
            tooth=values["spall_tooth"],
        ),
        crack=CrackFault(angle_deg=values["crack_angle"],
                         initial_angle_deg=values["crack_initial"]),
    )  # fmt: skip
    return GearboxConfig().replace(
        operating=OperatingPoint(speed_rpm=values["speed_rpm"], load_torque=values["load_torque"]),
        fault=fault,
        signal=SignalConfig(sample_rate=values["sample_rate"], noise_std=values["noise_std"]),
    )


@settings(
    max_examples=300, derandomize=True, database=None, deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)  # fmt: skip
@given(values=CONFIGURATIONS)
def test_every_accepted_configuration_runs_finite_or_is_refused_up_front(values):
    note(f"drawn: {values}")
    try:
        config = _config(values)
        sim = GearboxSimulator(config, warmup=0.05)
    except ConfigError as error:
        message = str(error)
        assert "\n" not in message, message
        assert " = " in message and ("allowed" in message or "must be" in message), message
        event(f"refused: {message.split(' = ')[0]}")
        return
    note(f"configuration: {configuration_text(config)}")
    chunk = sim.run(0.02)  # the guard raises DivergenceError if it leaves its bounds
    for name, values_ in chunk.channels().items():
        assert np.all(np.isfinite(values_)), f"{name} not finite: {configuration_text(config)}"
    assert np.all(np.abs(chunk.transmission_error) < 1e-3), configuration_text(config)
    event("ran")
