"""Scoring a user's detector against simulated fault scenarios.

``suite`` (scenarios, presets) and ``grading`` (the grades) need no ROS;
``runner`` runs a suite on a ROS graph; ``api.evaluate_detector`` ties them
together and ``report`` writes the scorecard. ``gearbox-sim evaluate`` is the
command line, ``pytest_plugin`` the ``gearbox_sim`` fixture.
"""

from .grading import AlarmTimeline, ScenarioGrade, SuiteGrades, grade_scenario, grade_suite
from .suite import BUILTIN_FAULT_TYPES, PRESETS, FaultType, RunSpec, Suite, load_suite, parse_suite

__all__ = [
    "AlarmTimeline", "ScenarioGrade", "SuiteGrades", "grade_scenario", "grade_suite",
    "BUILTIN_FAULT_TYPES", "PRESETS", "FaultType", "RunSpec", "Suite", "load_suite",
    "parse_suite",
]  # fmt: skip
