"""The grading of gearbox-sim evaluate on synthetic alarm timelines, and suite parsing (no ROS)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gearbox_sim_ros.evaluate.grading import (
    AlarmTimeline,
    grade_scenario,
    grade_suite,
    roc_curve,
    score_windows,
    zero_false_alarm_threshold,
)
from gearbox_sim_ros.evaluate.suite import load_suite, parse_suite
from gearbox_sim_ros.model.config import ConfigError
from gearbox_sim_ros.scenario import parse_scenario


def timeline(name, onset, alarms, duration=10.0, step=0.5, fault="spall", severity="severe"):
    times = tuple(step * (i + 1) for i in range(len(alarms)))
    return AlarmTimeline(name, duration, onset, times, tuple(alarms),
                         None if onset is None else fault, None if onset is None else severity,
                         None if onset is None else 40.0)  # fmt: skip


def test_detection_delay_is_the_first_rising_edge_after_the_onset():
    # messages at 0.5, 1.0, ... 10.0; alarm from 6.5 s; onset at 5.0 s
    alarms = [t >= 6.5 for t in np.arange(1, 21) * 0.5]
    g = grade_scenario(timeline("a", 5.0, alarms), window_s=3.0)
    assert g.detected and g.outcome == "detected"
    assert g.delay_s == pytest.approx(1.5)
    assert g.false_alarms == 0 and g.healthy_alarm_fraction == 0.0
    late = grade_scenario(timeline("a", 5.0, alarms), window_s=1.0)
    assert not late.detected and late.outcome == "late" and late.delay_s == pytest.approx(1.5)


def test_a_message_at_the_onset_is_about_healthy_data():
    alarms = [t >= 5.0 for t in np.arange(1, 21) * 0.5]  # first alarm stamped exactly at onset
    g = grade_scenario(timeline("a", 5.0, alarms), window_s=3.0)
    assert g.false_alarms == 1 and g.alarm_at_onset and not g.detected
    assert g.outcome == "alarm_at_onset" and g.delay_s is None
    assert g.meaningless_delay_s == pytest.approx(0.5)


def test_false_alarms_are_episodes_and_their_time_is_measured():
    # alarm on [1.0, 2.0) and [3.0, 3.5), then quiet; healthy run of 10 s
    states = {1.0: True, 1.5: True, 2.0: False, 3.0: True, 3.5: False}
    times = tuple(np.arange(1, 21) * 0.5)
    alarms = tuple(states.get(t, False) for t in times)
    g = grade_scenario(AlarmTimeline("h", 10.0, None, times, alarms), window_s=3.0)
    assert g.outcome == "healthy_false_alarm" and g.false_alarms == 2
    assert g.healthy_alarm_fraction == pytest.approx(1.5 / 10.0)
    s = grade_suite([AlarmTimeline("h", 10.0, None, times, alarms)], 3.0).summary
    assert s["false_alarms_per_hour_healthy_runs"] == pytest.approx(2 / (10 / 3600))
    assert s["detection_rate"] is None and s["false_alarms_per_hour_before_onset"] is None


def test_an_alarm_that_clears_and_rises_again_after_onset_is_credited():
    alarms = [True, True, False, False, False, False, False, False, False, False,
              False, True, True]  # fmt: skip
    g = grade_scenario(timeline("a", 5.0, alarms), window_s=3.0)
    assert g.false_alarms == 1 and not g.alarm_at_onset
    assert g.detected and g.delay_s == pytest.approx(6.0 - 5.0)


def test_suite_rates_per_fault_and_severity_and_flags():
    detect = [t >= 6.0 for t in np.arange(1, 21) * 0.5]
    miss = [False] * 20
    always = [True] * 20
    runs = [
        timeline("s1", 5.0, detect, severity="severe"),
        timeline("s2", 5.0, miss, severity="mild"),
        timeline("c1", 5.0, detect, fault="crack"),
        timeline("h", None, miss),
    ]
    g = grade_suite(runs, 3.0)
    assert g.detection["spall"]["severe"]["rate"] == 1.0
    assert g.detection["spall"]["mild"]["rate"] == 0.0
    assert g.detection["crack"]["severe"]["median_delay_s"] == pytest.approx(1.0)
    assert g.summary["detection_rate"] == pytest.approx(2 / 3)
    assert g.summary["median_delay_s"] == pytest.approx(1.0)
    assert g.flags == []
    bad = grade_suite([timeline("s", 5.0, always), timeline("h", None, always)], 3.0)
    assert bad.summary["detection_rate"] == 0.0 and bad.summary["alarm_at_onset_runs"] == 1
    assert bad.summary["healthy_alarm_fraction"] > 0.9
    assert any(f.startswith("always alarming") for f in bad.flags)
    silent = grade_suite([AlarmTimeline("q", 10.0, 5.0, (), (), "spall", "severe", 40.0)], 3.0)
    assert silent.summary["detection_rate"] == 0.0
    assert any("said nothing" in f for f in silent.flags)


def test_roc_auc_and_the_zero_false_alarm_threshold():
    healthy = np.array([0.1, 0.2, 0.3, 0.4])
    faulty = np.array([0.35, 0.5, 0.6, 0.2])
    roc = roc_curve(healthy, faulty)
    # pairs (faulty > healthy): 0.35 beats 3, 0.5 and 0.6 beat 4, 0.2 beats 1 and ties 1
    assert roc["auc"] == pytest.approx((3 + 4 + 4 + 1 + 0.5) / 16)
    assert roc["fpr"][0] == 0.0 and roc["fpr"][-1] == 1.0 and roc["tpr"][-1] == 1.0
    th = zero_false_alarm_threshold(healthy)
    assert th > 0.4 and not np.any(healthy >= th) and th == np.nextafter(0.4, math.inf)
    scores = [0.0] * 10 + [0.5 * k for k in range(1, 11)]
    tl = timeline("s", 5.0, scores)
    h, f = score_windows([tl])
    assert h.size == 10 and f.size == 10
    assert roc_curve(h, f)["auc"] == 1.0
    g = grade_suite([tl], 3.0, threshold=1.0)
    assert g.scenarios[0].delay_s == pytest.approx(1.0)


def test_presets_expand_to_valid_scenarios_on_the_chunk_grid():
    smoke = load_suite(preset="smoke")
    assert [r.run_id for r in smoke.runs] == ["healthy-s1", "spall-severe-s1", "crack-severe-s1"]
    bench = load_suite(preset="cm-benchmark")
    faults = {(r.fault_type, r.severity) for r in bench.runs if r.fault_type}
    assert faults == {(f, s) for f in ("spall", "crack") for s in ("mild", "moderate", "severe")}
    assert {r.seed for r in bench.runs} == {1, 2, 3}
    assert sum(r.fault_type is None for r in bench.runs) == 3
    spall = next(r for r in smoke.runs if r.fault_type == "spall")
    assert spall.onset_s == 8.0 and spall.node_parameters["seed"] == 1
    scenario = parse_scenario(spall.events)  # the package's own scenario format
    assert scenario.events[0].at == 8.0
    assert scenario.events[0].values == {
        "spall_length_mm": 2.0, "spall_depth_mm": 1.0, "spall_width_mm": 40.0
    }  # fmt: skip


def test_suite_format_takes_new_fault_types_growth_profiles_and_names_bad_fields():
    suite = parse_suite({
        "name": "custom",
        "fault_types": {"deep_spall": {"parameter": "spall_depth_mm",
                                       "fixed": {"spall_length_mm": 2.0, "spall_width_mm": 20.0},
                                       "levels": {"low": 0.5, "high": 2.0}}},
        "scenarios": [{"name": "d", "fault": "deep_spall", "severities": ["high", 1.0],
                       "run_in_s": 2.0, "after_s": 1.0, "grow_s": 0.5, "seeds": [4],
                       "profile": [{"from": 0.0, "to": 3.0, "ramp": {"speed_rpm": [1500, 1800]}}]}],
    })  # fmt: skip
    assert [r.run_id for r in suite.runs] == ["d-high-s4", "d-spall_depth_mm1-s4"]
    events = suite.runs[0].events
    assert events[1]["set"]["spall_depth_mm"] == 0.0  # grows from nothing ...
    assert events[2]["ramp"] == {"spall_depth_mm": [0.0, 2.0]}  # ... to the severity
    bad = [
        ({"scenarios": [{"name": "x", "fault": "wear", "run_in_s": 1, "after_s": 1}]}, "wear"),
        ({"scenarios": [{"name": "x", "fault": "spall", "run_in_s": 1.05, "after_s": 1}]},
         "chunk grid"),
        ({"scenarios": [{"name": "x", "duration_s": 2}], "node": {"seed": 3}}, "node.seed"),
        ({"scenarios": [{"name": "x", "fault": "spall", "severities": [99.0], "run_in_s": 1,
                         "after_s": 1}]}, "spall_width_mm"),
    ]  # fmt: skip
    for data, word in bad:
        with pytest.raises(ConfigError, match=word):
            parse_suite(data)
