"""The installed pytest plugin: the gearbox_sim fixture and the gearbox_evaluate helper.

These tests use the fixtures as a user's test would: they come from the
``pytest11`` entry point of the installed package, not from a conftest.
"""

from __future__ import annotations

import sys
from importlib import metadata
from pathlib import Path

import pytest

DUMMY = f"{sys.executable} {Path(__file__).parent / 'detectors' / 'dummy_detector.py'}"


def test_the_plugin_is_registered_as_a_pytest11_entry_point(pytestconfig):
    points = {e.name: e.value for e in metadata.entry_points(group="pytest11")}
    assert points.get("gearbox_sim") == "gearbox_sim_ros.evaluate.pytest_plugin"
    assert pytestconfig.pluginmanager.has_plugin("gearbox_sim")


SCENARIO = """
- at: 0.5
  set: {spall_length_mm: 2.0, spall_width_mm: 20.0, spall_depth_mm: 1.0}
  label: spall
"""


@pytest.mark.timeout(180)
@pytest.mark.gearbox_sim(parameters={"noise_std": 0.02, "rate_factor": 2.0}, scenario=SCENARIO)
def test_gearbox_sim_fixture_runs_a_scenario_sets_parameters_and_reads_diagnostics(gearbox_sim):
    spall = gearbox_sim.wait_for_fault(lambda s: s.spall_width > 0, timeout=30)
    assert spall.effective_sample_index == 25600  # 0.5 s at 51.2 kHz, a chunk boundary
    assert "spall" in spall.label
    gearbox_sim.set(crack_angle_deg=30)  # an int for a double parameter is meant as 30.0
    crack = gearbox_sim.wait_for_fault("crack 30deg", timeout=30)
    assert crack.id > spall.id and crack.crack_angle == pytest.approx(0.5236, rel=1e-3)
    with pytest.raises(ValueError, match="spall_width_mm"):
        gearbox_sim.set(spall_width_mm=500.0)
    diag = gearbox_sim.diagnostics()
    sim = diag["gearbox_sim: simulation"]
    assert sim["values"]["rate_factor"] == "2" and "crack 30deg" in sim["values"]["fault_label"]
    assert gearbox_sim.simulated_s > 0.5


@pytest.mark.timeout(180)
def test_gearbox_evaluate_helper_returns_the_grades(gearbox_evaluate):
    suite = {
        "name": "mine", "detection_window_s": 2.0, "seeds": [3],
        "scenarios": [{"name": "spall", "fault": "spall", "severities": ["severe"],
                       "run_in_s": 1.0, "after_s": 2.0}],
    }  # fmt: skip
    grades = gearbox_evaluate(f"{DUMMY} onset --delay 0.5 --ros-args -p use_sim_time:=true",
                              "/detector/alarm", suite)  # fmt: skip
    assert grades.summary["detection_rate"] == 1.0
    assert abs(grades.summary["median_delay_s"] - 0.5) <= 0.1 + 1e-9  # within one chunk
