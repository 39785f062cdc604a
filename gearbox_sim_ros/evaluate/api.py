"""``evaluate_detector``: run a suite against a detector, grade it, write the scorecard."""

from __future__ import annotations

import math
import shlex
import statistics
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .grading import (
    SuiteGrades,
    grade_suite,
    roc_curve,
    score_windows,
    sweep_thresholds,
    zero_false_alarm_threshold,
)
from .report import build_report, versions, write_report
from .suite import Suite

TIMING_TEXT = {
    "stamp": "the message's header stamp: the end of the window it judged",
    "arrival": "the end of the newest chunk the harness had when the message arrived, "
    "to within one chunk either way",
}


@dataclass
class EvaluationResult:
    grades: SuiteGrades
    report: dict[str, Any]
    errors: list[dict[str, str]]
    out_dir: Path


def _clean(value: Any) -> Any:
    """NaN and infinities become None, so the JSON is strict."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    return value


def evaluate_detector(
    suite: Suite, alarm_topic: str, out_dir: str | Path, detector: str | None = None,
    speed: float = 4.0, domain_id: int | None = None, status_name: str = "",
    threshold: float | None = None, progress: Callable[[str], None] | None = None,
    command: str | None = None,
) -> EvaluationResult:  # fmt: skip
    """Run ``suite`` against ``detector`` (a command; None: attach to a running one).

    Returns the grades and the report, and writes ``scorecard.md``,
    ``scorecard.json``, the figures and ``suite.yaml`` to ``out_dir``. Failed
    runs are listed in ``errors`` and not graded.
    """
    from .runner import run_suite  # rclpy only here: the rest works without ROS

    out = Path(out_dir)
    ev = run_suite(suite, alarm_topic, out, detector, speed, domain_id, status_name, progress)
    score = ev.alarm_type.endswith(("Float64", "Float32"))
    roc = sweep = None
    threshold_text = ""
    if score:
        healthy, faulty = score_windows(ev.timelines)
        if healthy.size and faulty.size:
            roc = roc_curve(healthy, faulty)
        sweep = sweep_thresholds(ev.timelines, suite.detection_window_s)
        if threshold is None:
            if not healthy.size:
                raise ValueError("no healthy score windows: give --threshold")
            threshold = zero_false_alarm_threshold(healthy)
            threshold_text = ("the lowest with no healthy window above it, chosen on this "
                              "suite's own data (optimistic)")  # fmt: skip
        else:
            threshold_text = "given with --threshold"
    grades = grade_suite(ev.timelines, suite.detection_window_s, threshold if score else None)
    speeds = [r.achieved_speed for r in ev.records if math.isfinite(r.achieved_speed)]
    errors = [{"run_id": r.run_id, "error": r.error} for r in ev.records if r.error]
    facts = {
        "suite": suite.name,
        "detector": ev.detector if ev.detector is not None else "(attached to a running detector)",
        "detector_node": ev.detector_node,
        "detector_use_sim_time": ev.detector_sim_time,
        "alarm_topic": ev.alarm_topic,
        "alarm_type": ev.alarm_type,
        "timing": ev.timing,
        "timing_text": TIMING_TEXT[ev.timing],
        "speed_mode": (f"faster than real time with /clock ({ev.rate_factor:g}x)"
                       if ev.rate_factor != 1.0 else
                       "real time (1x): the detector does not use simulated time"),
        "rate_factor": ev.rate_factor,
        "achieved_speed": statistics.median(speeds) if speeds else None,
        "runs": len(ev.records),
        "simulated_s": sum(r.simulated_s for r in ev.records),
        "wall_s": ev.wall_s,
        "domain_id": ev.domain_id,
        "seeds": sorted({r.seed for r in suite.runs}),
        "fault_parameters": {n: t.parameter for n, t in suite.fault_types.items()},
        "errors": errors,
        "threshold_text": threshold_text,
        "command": command or " ".join(shlex.quote(a) for a in sys.argv),
        "versions": versions(),
    }  # fmt: skip
    report = _clean(build_report(grades, facts, [r.as_dict() for r in ev.records], roc, sweep))
    write_report(report, suite.source, out)
    return EvaluationResult(grades, report, errors, out)
