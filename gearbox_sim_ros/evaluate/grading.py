"""Grading a detector from its alarm timeline (pure Python and numpy, no ROS).

A run yields an :class:`AlarmTimeline`: the detector's messages as
``(time, value)`` in simulated seconds since sample 0 of the run, and the
ground-truth fault onset (or None for a healthy-only run). ``value`` is a
bool (alarm or not) or, for a scalar-score detector, a float compared with a
threshold.

Definitions (the scorecard states them too):

* A message at time ``t`` speaks for the data up to ``t``; so a message at or
  before the onset is about healthy data, one after it may know the fault.
* The detector's state holds from one message to the next; before its first
  message it is "no alarm".
* A *false alarm* is an alarm episode (a rising edge, or a first message that
  is an alarm) at or before the onset, or anywhere in a healthy-only run;
  the rate is episodes per hour of healthy signal.
* A *detection* is the first rising edge after the onset within the detection
  window; its *delay* is its time minus the onset (> 0 by construction).
  A detector already in alarm at the onset and staying so has no rising edge:
  it is not credited, and its "delay" (first alarm message after the onset)
  is reported as meaningless.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

#: a detector in alarm for at least this fraction of the healthy signal is flagged
ALWAYS_ALARMING_FRACTION = 0.9


@dataclass(frozen=True)
class AlarmTimeline:
    """What one scenario run observed; times in simulated s since sample 0."""

    scenario: str
    duration_s: float
    onset_s: float | None
    times: tuple[float, ...]
    values: tuple[Any, ...]  # bool alarms, or float scores
    fault_type: str | None = None
    severity: str | None = None
    severity_value: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if len(self.times) != len(self.values):
            raise ValueError("times and values must have the same length")
        if any(b < a for a, b in zip(self.times, self.times[1:], strict=False)):
            raise ValueError(f"{self.scenario}: alarm times must not decrease")

    @property
    def healthy_only(self) -> bool:
        return self.onset_s is None

    @property
    def is_score(self) -> bool:
        return any(not isinstance(v, bool | np.bool_) for v in self.values)

    def alarms(self, threshold: float | None = None) -> list[bool]:
        """The alarm state of each message (scores: ``value >= threshold``)."""
        if not self.is_score:
            return [bool(v) for v in self.values]
        if threshold is None:
            raise ValueError(f"{self.scenario}: a score timeline needs a threshold")
        return [float(v) >= threshold for v in self.values]


@dataclass(frozen=True)
class ScenarioGrade:
    """The grades of one run (see the module docstring for the definitions)."""

    scenario: str
    fault_type: str | None
    severity: str | None
    severity_value: float | None
    seed: int
    onset_s: float | None
    duration_s: float
    healthy_s: float
    messages: int
    first_message_s: float | None
    false_alarms: int
    healthy_alarm_fraction: float
    alarm_at_onset: bool
    detected: bool
    delay_s: float | None  # delay of the credited (or late) detection
    meaningless_delay_s: float | None  # first alarm after an onset already in alarm
    outcome: str  # healthy_ok, healthy_false_alarm, detected, late, missed, alarm_at_onset

    def as_dict(self) -> dict[str, Any]:
        return dict(self.__dict__)


def _edges(times: Sequence[float], alarms: Sequence[bool]) -> list[float]:
    """Times of the rising edges (a first message in alarm is one)."""
    edges, previous = [], False
    for t, a in zip(times, alarms, strict=True):
        if a and not previous:
            edges.append(t)
        previous = a
    return edges


def _alarm_time(times: Sequence[float], alarms: Sequence[bool], start: float, end: float) -> float:
    """Seconds of [start, end] during which the detector's state was alarm."""
    total = 0.0
    for i, (t, a) in enumerate(zip(times, alarms, strict=True)):
        if not a:
            continue
        t_next = times[i + 1] if i + 1 < len(times) else math.inf
        lo, hi = max(t, start), min(t_next, end)
        if hi > lo:
            total += hi - lo
    return total


def grade_scenario(
    timeline: AlarmTimeline, window_s: float, threshold: float | None = None
) -> ScenarioGrade:
    """Grade one run; ``window_s`` is the detection window after the onset (s)."""
    if not window_s > 0:
        raise ValueError(f"detection window = {window_s!r} must be > 0 s")
    times = list(timeline.times)
    alarms = timeline.alarms(threshold)
    onset = timeline.onset_s
    healthy_end = timeline.duration_s if onset is None else onset
    edges = _edges(times, alarms)
    false_alarms = sum(1 for t in edges if t <= healthy_end)
    fraction = (
        _alarm_time(times, alarms, 0.0, healthy_end) / healthy_end if healthy_end > 0 else 0.0
    )
    common = dict(
        scenario=timeline.scenario, fault_type=timeline.fault_type,
        severity=timeline.severity, severity_value=timeline.severity_value,
        seed=timeline.seed, onset_s=onset, duration_s=timeline.duration_s,
        healthy_s=healthy_end, messages=len(times), first_message_s=times[0] if times else None,
        false_alarms=false_alarms,
        healthy_alarm_fraction=fraction,
    )  # fmt: skip
    if onset is None:
        outcome = "healthy_false_alarm" if false_alarms else "healthy_ok"
        return ScenarioGrade(
            **common, alarm_at_onset=False, detected=False, delay_s=None,
            meaningless_delay_s=None, outcome=outcome,
        )  # fmt: skip
    before = [a for t, a in zip(times, alarms, strict=True) if t <= onset]
    at_onset = bool(before and before[-1])
    after_edges = [t for t in edges if t > onset]
    delay = after_edges[0] - onset if after_edges else None
    meaningless = None
    if at_onset:
        first_after = next((t for t, a in zip(times, alarms, strict=True) if t > onset and a), None)
        meaningless = None if first_after is None else first_after - onset
    detected = delay is not None and delay <= window_s
    if detected:
        outcome = "detected"
    elif at_onset:
        outcome = "alarm_at_onset"
    elif delay is not None:
        outcome = "late"
    else:
        outcome = "missed"
    return ScenarioGrade(
        **common, alarm_at_onset=at_onset, detected=detected, delay_s=delay,
        meaningless_delay_s=meaningless, outcome=outcome,
    )  # fmt: skip


# ------------------------------------------------------------------ suite


@dataclass
class SuiteGrades:
    """Grades over a suite (see :func:`grade_suite`)."""

    window_s: float
    threshold: float | None
    scenarios: list[ScenarioGrade]
    detection: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    summary: dict[str, Any] = field(default_factory=dict)
    flags: list[str] = field(default_factory=list)

    def as_dict(self) -> dict[str, Any]:
        return {
            "window_s": self.window_s,
            "threshold": self.threshold,
            "summary": self.summary,
            "flags": self.flags,
            "detection": self.detection,
            "scenarios": [g.as_dict() for g in self.scenarios],
        }


def _per_hour(count: int, seconds: float) -> float | None:
    return count / (seconds / 3600.0) if seconds > 0 else None


def grade_suite(
    timelines: Sequence[AlarmTimeline], window_s: float, threshold: float | None = None
) -> SuiteGrades:
    """Grade every run and sum up: rates per fault type and severity, delays, false alarms."""
    grades = [grade_scenario(t, window_s, threshold) for t in timelines]
    faulty = [g for g in grades if g.onset_s is not None]
    healthy_runs = [g for g in grades if g.onset_s is None]
    detection: dict[str, dict[str, dict[str, Any]]] = {}
    for g in faulty:
        cell = detection.setdefault(g.fault_type or "?", {}).setdefault(
            g.severity or "?", {"severity_value": g.severity_value, "runs": 0, "detected": 0,
                                "delays_s": []},
        )  # fmt: skip
        cell["runs"] += 1
        if g.detected:
            cell["detected"] += 1
            cell["delays_s"].append(g.delay_s)
    for levels in detection.values():
        for cell in levels.values():
            cell["rate"] = cell["detected"] / cell["runs"]
            cell["median_delay_s"] = (
                float(np.median(cell["delays_s"])) if cell["delays_s"] else None
            )
    delays = [g.delay_s for g in faulty if g.detected]
    pre_s = sum(g.healthy_s for g in faulty)
    pre_fa = sum(g.false_alarms for g in faulty)
    run_s = sum(g.healthy_s for g in healthy_runs)
    run_fa = sum(g.false_alarms for g in healthy_runs)
    healthy_s = pre_s + run_s
    alarm_s = sum(g.healthy_alarm_fraction * g.healthy_s for g in grades)
    fraction = alarm_s / healthy_s if healthy_s > 0 else 0.0
    summary = {
        "faulty_runs": len(faulty),
        "healthy_runs": len(healthy_runs),
        "detected": sum(g.detected for g in faulty),
        "detection_rate": (sum(g.detected for g in faulty) / len(faulty)) if faulty else None,
        "median_delay_s": float(np.median(delays)) if delays else None,
        "delays_s": delays,
        "false_alarms_before_onset": pre_fa,
        "healthy_s_before_onset": pre_s,
        "false_alarms_per_hour_before_onset": _per_hour(pre_fa, pre_s),
        "false_alarms_healthy_runs": run_fa,
        "healthy_s_healthy_runs": run_s,
        "false_alarms_per_hour_healthy_runs": _per_hour(run_fa, run_s),
        "healthy_alarm_fraction": fraction,
        "alarm_at_onset_runs": sum(g.alarm_at_onset for g in faulty),
        "messages": sum(g.messages for g in grades),
    }
    flags = []
    if healthy_s > 0 and fraction >= ALWAYS_ALARMING_FRACTION:
        flags.append(
            f"always alarming: in alarm for {100 * fraction:.0f} % of the healthy signal "
            f"(>= {100 * ALWAYS_ALARMING_FRACTION:.0f} %); its delays are meaningless"
        )
    if summary["alarm_at_onset_runs"]:
        flags.append(
            f"already in alarm at the onset in {summary['alarm_at_onset_runs']} of "
            f"{len(faulty)} faulty runs: not credited as detections"
        )
    if summary["messages"] == 0:
        flags.append("no alarm-topic message at all: the detector said nothing")
    elif not any(g.false_alarms or g.detected or g.delay_s is not None for g in grades):
        flags.append("never alarmed in any run")
    return SuiteGrades(window_s, threshold, grades, detection, summary, flags)


# ------------------------------------------------------------------ scores


def score_windows(timelines: Sequence[AlarmTimeline]) -> tuple[np.ndarray, np.ndarray]:
    """Scores of the healthy windows (at or before onset) and of the faulty ones (after)."""
    healthy, faulty = [], []
    for tl in timelines:
        for t, v in zip(tl.times, tl.values, strict=True):
            if tl.onset_s is None or t <= tl.onset_s:
                healthy.append(float(v))
            else:
                faulty.append(float(v))
    return np.asarray(healthy, dtype=float), np.asarray(faulty, dtype=float)


def roc_curve(healthy: np.ndarray, faulty: np.ndarray) -> dict[str, Any]:
    """ROC of "score >= threshold" over windows; AUC by the Mann-Whitney statistic.

    Returns thresholds (descending), false- and true-positive rates (from
    (0, 0) to (1, 1)) and the AUC, the probability that a faulty window
    scores above a healthy one (ties count half).
    """
    if healthy.size == 0 or faulty.size == 0:
        raise ValueError("a ROC needs healthy and faulty windows")
    thresholds = np.unique(np.concatenate([healthy, faulty]))[::-1]
    fpr = [0.0] + [float(np.mean(healthy >= th)) for th in thresholds]
    tpr = [0.0] + [float(np.mean(faulty >= th)) for th in thresholds]
    h = np.sort(healthy)
    below = np.searchsorted(h, faulty, side="left")
    ties = np.searchsorted(h, faulty, side="right") - below
    auc = float((below.sum() + 0.5 * ties.sum()) / (healthy.size * faulty.size))
    return {"thresholds": [float(t) for t in thresholds], "fpr": fpr, "tpr": tpr, "auc": auc}


def zero_false_alarm_threshold(healthy: np.ndarray) -> float:
    """The lowest threshold at which no healthy window alarms (just above the largest)."""
    if healthy.size == 0:
        raise ValueError("no healthy windows to set a threshold from")
    return float(np.nextafter(healthy.max(), math.inf))


def sweep_thresholds(
    timelines: Sequence[AlarmTimeline], window_s: float, count: int = 25
) -> list[dict[str, Any]]:
    """Suite grades at ``count`` thresholds spread over the scores' quantiles."""
    scores = np.concatenate([np.asarray(t.values, dtype=float) for t in timelines if t.values])
    if scores.size == 0:
        return []
    levels = np.unique(np.quantile(scores, np.linspace(0.0, 1.0, count)))
    rows = []
    for th in levels:
        s = grade_suite(timelines, window_s, float(th)).summary
        rows.append({
            "threshold": float(th),
            "detection_rate": s["detection_rate"],
            "median_delay_s": s["median_delay_s"],
            "false_alarms_per_hour_before_onset": s["false_alarms_per_hour_before_onset"],
            "false_alarms_per_hour_healthy_runs": s["false_alarms_per_hour_healthy_runs"],
            "healthy_alarm_fraction": s["healthy_alarm_fraction"],
        })  # fmt: skip
    return rows
