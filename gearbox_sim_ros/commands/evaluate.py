"""``gearbox-sim evaluate``: score a detector against fault scenarios (see evaluate/)."""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

from ..model.config import ConfigError


def register(subparsers: Any) -> None:
    p = subparsers.add_parser(
        "evaluate",
        help="run fault scenarios against a detector node and grade it (scorecard)",
        description="Starts the simulator (and the detector command) on a ROS domain, runs "
        "each scenario of the suite, watches the alarm topic and writes scorecard.md/.json, "
        "figures and what is needed to repeat the run to --out.",
    )
    who = p.add_mutually_exclusive_group(required=True)
    who.add_argument("--detector", metavar="CMD",
                     help="command that starts the detector (restarted for every run)")
    who.add_argument("--attach", action="store_true",
                     help="use a detector already running on the domain instead")  # fmt: skip
    p.add_argument("--alarm-topic", required=True,
                   help="DiagnosticArray, Bool, ConditionIndicators, Float64 or Float32 topic")
    which = p.add_mutually_exclusive_group(required=True)
    which.add_argument("--suite", metavar="FILE", help="suite YAML (see evaluate/suite.py)")
    which.add_argument("--preset", help="smoke or cm-benchmark")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--speed", type=float, default=4.0,
                   help="rate factor when the detector uses simulated time (default 4)")
    p.add_argument("--domain-id", type=int, default=None,
                   help="ROS domain (default: ROS_DOMAIN_ID; else a random private one in "
                   "150..199, or 0 with --attach)")
    p.add_argument("--status-name", default="",
                   help="DiagnosticArray: only statuses whose name contains this")
    p.add_argument("--threshold", type=float, default=None,
                   help="scalar scores: alarm at score >= this (default: the lowest "
                   "threshold without a healthy window above it)")  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..evaluate.api import evaluate_detector
    from ..evaluate.runner import EvaluationError
    from ..evaluate.suite import load_suite

    suite = load_suite(args.suite, args.preset)  # ConfigError: one line, exit 2 (cli.py)
    command = "gearbox-sim " + " ".join(shlex.quote(a) for a in sys.argv[1:])
    try:
        result = evaluate_detector(
            suite, args.alarm_topic, args.out, None if args.attach else args.detector,
            args.speed, args.domain_id, args.status_name, args.threshold,
            progress=lambda text: print(f"[evaluate] {text}", flush=True), command=command,
        )  # fmt: skip
    except (EvaluationError, ValueError) as error:
        raise ConfigError(str(error)) from None
    s = result.grades.summary
    print(
        f"[evaluate] detection rate {s['detection_rate']}, median delay {s['median_delay_s']} s, "
        f"false alarms {s['false_alarms_before_onset']} before onset, "
        f"{s['false_alarms_healthy_runs']} in healthy runs; {args.out}/scorecard.md"
    )
    for flag in result.grades.flags:
        print(f"[evaluate] flag: {flag}")
    for e in result.errors:
        print(f"[evaluate] run {e['run_id']} failed: {e['error']}", file=sys.stderr)
    return 1 if result.errors else 0
