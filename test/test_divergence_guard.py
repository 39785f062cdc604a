"""The divergence guard (issue 8 item 3): a run that leaves the model's range is
an error, never a published sample; the simulator and the session go back to
the last accepted configuration and state."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model.simulator import DivergenceError
from gearbox_sim_ros.session import SimulationSession

#: a live change the model cannot take: 5000 N m on a shaft cracked through half
#: its section deflects it by millimetres
DIVERGING = {"crack_angle_deg": 180.0, "load_torque_nm": 5000.0}


N_DOF = 18  # the paper's gearbox; pinion x is 0, race 1 x is 6, race 1 y is 7


def _kernel_status(y: np.ndarray, bound: float) -> int:
    sim = GearboxSimulator(GearboxConfig().paper_ideal(), warmup=0.0)
    fir = np.ones((1, 1))  # one phase of one tap: no filtering
    kernel = sim._kernel
    # 2 steps per sample (down 2, up 1), 4 samples; the status, not the steps refined
    status, _ = kernel.module.advance(
        y, np.zeros(kernel.n_phases), sim._params, sim._table_values, sim._ball_cos,
        sim._ball_sin, sim._exact, sim.time_step, 2, 1, 4, fir, np.zeros(1, dtype=np.int64),
        np.zeros((2, kernel.n_raw)), np.zeros(2, dtype=np.int64), np.empty((4, kernel.n_raw)),
        np.empty((0, 1)), bound, np.empty(0), np.empty(0),
    )  # fmt: skip
    return int(status)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_kernel_reports_a_non_finite_state_despite_fastmath(bad):
    """fastmath lets the compiler assume finite floats; the guard tests the bits."""
    y = GearboxSimulator(GearboxConfig().paper_ideal(), warmup=0.0).state
    assert _kernel_status(y.copy(), 1e-3) == -1
    sensor = y.copy()
    sensor[N_DOF + 17] = bad  # a sensor velocity, far from the mesh: still seen
    assert 0 <= _kernel_status(sensor, 1e-3) <= 3
    y[N_DOF + 2] = bad  # the pinion's speed: in the transmission error at once
    assert _kernel_status(y, 1e-3) == 0


def test_kernel_reports_a_displacement_beyond_its_bound():
    """The transmission error after every sample; the shaft and bearing
    deflections after every GUARD_PERIOD-th sample and the last. On the ideal
    gearbox, whose static TE (0.9 um) is well below the shaft's deflection (the
    realistic one's pitch deviations are part of its TE)."""
    sim = GearboxSimulator(GearboxConfig().paper_ideal(), warmup=0.0)
    y = sim.state
    alpha = sim.config.gears.pressure_angle
    rb1, rb2 = sim.geometry.base_radius1, sim.geometry.base_radius2
    te = (
        (y[3] - y[0]) * np.cos(alpha) + (y[1] - y[4]) * np.sin(alpha) + rb1 * y[2] + rb2 * y[5]
    )  # the paper's eq 47; pinion x, y, theta = 0, 1, 2, gear = 3, 4, 5
    shaft_deflection = abs(y[0] - y[6])  # under the gravity and the mesh force (2.7 um)
    assert shaft_deflection > 2.5 * abs(te)  # TE 0.9 um
    assert _kernel_status(y.copy(), 10 * shaft_deflection) == -1
    assert _kernel_status(y.copy(), 0.5 * shaft_deflection) == 3  # checked at the last sample
    assert _kernel_status(y.copy(), 0.5 * abs(te)) == 0  # checked at every sample


def test_a_diverging_chunk_raises_and_leaves_the_simulator_as_it_was():
    sim = GearboxSimulator(GearboxConfig(), warmup=0.02)
    sim.advance(2048)
    before = sim.state
    accepted = sim.config
    sim.update(
        operating=accepted.operating.__class__(speed_rpm=1500.0, load_torque=5000.0),
        crack=accepted.fault.crack.__class__(angle_deg=180.0),
    )
    with pytest.raises(DivergenceError) as error:
        sim.advance(2048)
    message = str(error.value)
    assert "\n" not in message
    assert "beyond the physical bound +-1 mm" in message
    assert "load 5000 N m, crack 180 deg" in message
    np.testing.assert_array_equal(sim.state, before)
    assert sim.sample_index == 2048
    # back on the accepted configuration it continues exactly as an undisturbed run
    sim.reconfigure(accepted)
    resumed = sim.advance(1024)
    reference = GearboxSimulator(GearboxConfig(), warmup=0.02)
    reference.advance(2048)
    np.testing.assert_array_equal(resumed.accel, reference.advance(1024).accel)


def test_session_rejects_the_change_and_publishes_only_finite_samples():
    session = SimulationSession(GearboxConfig())
    session.step()
    session.request(DIVERGING)
    publications = session.step()
    assert session.rejected is not None
    assert session.rejected.startswith(
        "change rejected (crack_angle_deg=180.0, load_torque_nm=5000.0): the model diverged"
    )
    assert session.config == GearboxConfig()  # the last accepted configuration
    assert session.fault_label.id == 0 and session.fault_label.label == "healthy"
    chunks = [p for p in publications if p.topic.endswith("accel")]
    assert len(chunks) == 1
    data = np.asarray(chunks[0].fields["data"], dtype=float)
    assert np.all(np.isfinite(data)) and np.abs(data).max() < 100.0
    session.step()
    assert session.rejected is None


def test_generate_stops_with_one_line_and_marks_the_bag_failed(tmp_path):
    """Offline, a scenario change the model cannot take ends the run: one line
    naming the configuration, rc 1, and the bag is closed as failed."""
    scenario = tmp_path / "diverge.yaml"
    scenario.write_text(yaml.safe_dump([{"at": 0.2, "set": DIVERGING}]))
    out = tmp_path / "bag"
    proc = subprocess.run(
        [sys.executable, "-m", "gearbox_sim_ros.cli", "generate", "--duration", "0.5",
         "--scenario", str(scenario), "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 1, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith("gearbox-sim generate: error: change rejected (")
    assert "load 5000 N m, crack 180 deg" in lines[0]
    meta = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["custom_data"]["gearbox_sim.failed"] == lines[0].split("error: ", 1)[1]
    assert meta["message_count"] > 0  # what came before the change is kept
