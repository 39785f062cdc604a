"""The scorecard: Markdown, JSON with the same numbers, PNG figures, what to repeat it (no ROS)."""

from __future__ import annotations

import json
import math
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

from .. import __version__
from .grading import SuiteGrades

FIGURES = {
    "rate": "detection_rate_vs_severity.png",
    "delay": "delay_distribution.png",
    "roc": "roc.png",
}


def versions() -> dict[str, str]:
    """Versions of what ran the evaluation (package, Python, ROS wheels, numerics)."""
    out = {"gearbox_sim_ros": __version__, "python": sys.version.split()[0],
           "platform": platform.platform()}  # fmt: skip
    for dist in ("ros-rclpy", "ros-rmw-fastrtps-cpp", "numpy", "scipy", "numba", "matplotlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=Path(__file__).parent, capture_output=True,
            text=True, timeout=5, check=False,
        ).stdout.strip()  # fmt: skip
    except OSError:
        commit = ""
    out["git_commit"] = commit or "unknown (not a git checkout)"
    return out


def _fmt(value: Any, digits: int = 3) -> str:
    if value is None:
        return "–"
    if isinstance(value, float):
        if math.isnan(value):
            return "–"
        return f"{value:.{digits}g}"
    return str(value)


def build_report(
    grades: SuiteGrades, facts: dict[str, Any], records: list[dict[str, Any]],
    roc: dict[str, Any] | None = None, sweep: list[dict[str, Any]] | None = None,
) -> dict[str, Any]:  # fmt: skip
    """The JSON document; the Markdown is written from it, so both hold the same numbers."""
    return {
        "facts": facts,
        "grades": grades.as_dict(),
        "roc": roc,
        "threshold_sweep": sweep,
        "runs": records,
    }


def markdown(report: dict[str, Any]) -> str:
    f, g = report["facts"], report["grades"]
    s = g["summary"]
    lines = [
        f"# Scorecard: {f['suite']}",
        "",
        f"Detector: `{f['detector']}` (node `{f['detector_node']}`), alarm topic "
        f"`{f['alarm_topic']}` of type `{f['alarm_type']}`.",
        "",
        f"Speed: **{f['speed_mode']}** (node `rate_factor` {f['rate_factor']:g}; measured "
        f"{_fmt(f['achieved_speed'])}× real time over the runs). Alarm times from "
        f"**{f['timing']}** ({f['timing_text']}). {f['runs']} runs, {f['simulated_s']:.0f} s of "
        f"signal in {f['wall_s']:.0f} s of wall time, ROS domain {f['domain_id']}.",
        "",
    ]
    if f["errors"]:
        lines += [f"**{len(f['errors'])} runs failed and are not graded:**", ""]
        lines += [f"- `{e['run_id']}`: {e['error']}" for e in f["errors"]] + [""]
    if g["flags"]:
        lines += ["**Flags:**", ""] + [f"- {flag}" for flag in g["flags"]] + [""]
    if g["threshold"] is not None:
        lines += [f"Scores graded at threshold {g['threshold']:.6g} ({f['threshold_text']}).", ""]
    lines += [
        "## Summary",
        "",
        f"A detection is the first rising edge of the alarm within {g['window_s']:g} s after "
        "the onset (ground truth: the first chunk whose fault state has a fault); a false "
        "alarm is an alarm episode starting at or before the onset or in a healthy-only run.",
        "",
        "| grade | value |",
        "|---|---|",
        f"| detection rate | {_fmt(s['detection_rate'])} ({s['detected']} of {s['faulty_runs']}) |",
        f"| median delay | {_fmt(s['median_delay_s'])} s |",
        f"| false alarms before onset | {s['false_alarms_before_onset']} in "
        f"{s['healthy_s_before_onset']:.0f} s = "
        f"{_fmt(s['false_alarms_per_hour_before_onset'])}/h |",
        f"| false alarms in healthy-only runs | {s['false_alarms_healthy_runs']} in "
        f"{s['healthy_s_healthy_runs']:.0f} s = "
        f"{_fmt(s['false_alarms_per_hour_healthy_runs'])}/h |",
        f"| time in alarm on healthy signal | {100 * s['healthy_alarm_fraction']:.1f} % |",
        f"| in alarm already at the onset | {s['alarm_at_onset_runs']} runs |",
    ]
    if report.get("roc"):
        lines.append(f"| ROC AUC over windows | {report['roc']['auc']:.4f} |")
    lines += ["", "## Detection rate by fault type and severity", "",
              "| fault | severity | value | runs | detected | rate | median delay (s) |",
              "|---|---|---|---|---|---|---|"]  # fmt: skip
    for fault, levels in g["detection"].items():
        for sev, cell in levels.items():
            lines.append(
                f"| {fault} | {sev} | {_fmt(cell['severity_value'])} | {cell['runs']} | "
                f"{cell['detected']} | {_fmt(cell['rate'])} | {_fmt(cell['median_delay_s'])} |"
            )
    lines += ["", "## Runs", "",
              "| run | seed | onset (s) | outcome | delay (s) | false alarms | messages | "
              "detector lag (s) |", "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    lags = {r["run_id"]: r.get("detector_lag_s") for r in report["runs"]}
    for r in g["scenarios"]:
        delay = _fmt(r["delay_s"])
        if r["meaningless_delay_s"] is not None and not r["detected"]:
            delay = f"{_fmt(r['meaningless_delay_s'])} (meaningless: in alarm at onset)"
        lines.append(
            f"| {r['scenario']} | {r['seed']} | {_fmt(r['onset_s'])} | {r['outcome']} | "
            f"{delay} | {r['false_alarms']} | {r['messages']} | "
            f"{_fmt(lags.get(r['scenario']))} |"
        )
    if report.get("threshold_sweep"):
        lines += ["", "## Threshold sweep", "",
                  "| threshold | detection rate | median delay (s) | FA/h before onset | "
                  "FA/h healthy runs |", "|---|---|---|---|---|"]  # fmt: skip
        for row in report["threshold_sweep"]:
            lines.append(
                f"| {row['threshold']:.6g} | {_fmt(row['detection_rate'])} | "
                f"{_fmt(row['median_delay_s'])} | "
                f"{_fmt(row['false_alarms_per_hour_before_onset'])} | "
                f"{_fmt(row['false_alarms_per_hour_healthy_runs'])} |"
            )
    lines += ["", "## Figures", ""]
    lines += [f"![{name}]({file})" for name, file in f["figures"].items()]
    lines += ["", "## To repeat", "", "The exact suite is `suite.yaml`; each run's node "
              "parameters (with its seed) and scenario are under `runs/<run>/`.", "",
              f"    {f['command']}", "", "Versions:", ""]  # fmt: skip
    lines += [f"- {k}: {v}" for k, v in f["versions"].items()]
    return "\n".join(lines) + "\n"


def figures(report: dict[str, Any], out_dir: Path) -> dict[str, str]:
    """PNG figures; returns name -> file (the ROC only for a scalar score)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = report["grades"]
    made: dict[str, str] = {}
    faults = list(g["detection"]) or ["(no faulty runs)"]
    fig, axes = plt.subplots(1, len(faults), figsize=(4 * len(faults), 3.6), squeeze=False)
    for ax, fault in zip(axes[0], faults, strict=True):
        levels = g["detection"].get(fault, {})
        cells = sorted(levels.items(), key=lambda kv: kv[1]["severity_value"] or 0.0)
        ax.plot([c["severity_value"] for _, c in cells], [c["rate"] for _, c in cells], "o-")
        for sev, c in cells:
            ax.annotate(f"{sev} ({c['detected']}/{c['runs']})", (c["severity_value"], c["rate"]),
                        textcoords="offset points", xytext=(4, 4), fontsize=8)  # fmt: skip
        ax.set_ylim(-0.05, 1.1)
        ax.set_xlabel(report["facts"].get("fault_parameters", {}).get(fault, "severity"))
        ax.set_ylabel("detection rate")
        ax.set_title(fault)
    fig.suptitle(f"detection rate vs severity ({g['window_s']:g} s window)")
    fig.tight_layout()
    fig.savefig(out_dir / FIGURES["rate"], dpi=100)
    plt.close(fig)
    made["detection rate vs severity"] = FIGURES["rate"]

    fig, ax = plt.subplots(figsize=(6, 4))
    delays = {}
    for r in g["scenarios"]:
        if r["detected"]:
            delays.setdefault(r["fault_type"], []).append(r["delay_s"])
    if delays:
        ax.hist(list(delays.values()), bins=20, label=list(delays), stacked=True)
        ax.legend()
    else:
        ax.text(0.5, 0.5, "no detections", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel("detection delay after the onset (s)")
    ax.set_ylabel("runs")
    ax.set_title("delay distribution")
    fig.tight_layout()
    fig.savefig(out_dir / FIGURES["delay"], dpi=100)
    plt.close(fig)
    made["delay distribution"] = FIGURES["delay"]

    roc = report.get("roc")
    if roc:
        fig, ax = plt.subplots(figsize=(4.5, 4.5))
        ax.plot(roc["fpr"], roc["tpr"], "-", drawstyle="steps-post")
        ax.plot([0, 1], [0, 1], ":", color="grey")
        ax.set_xlabel("false-positive rate (healthy windows)")
        ax.set_ylabel("true-positive rate (faulty windows)")
        ax.set_title(f"ROC, AUC = {roc['auc']:.3f}")
        fig.tight_layout()
        fig.savefig(out_dir / FIGURES["roc"], dpi=100)
        plt.close(fig)
        made["ROC"] = FIGURES["roc"]
    return made


def write_report(report: dict[str, Any], suite_source: dict[str, Any], out_dir: Path) -> None:
    """scorecard.md, scorecard.json, the figures and suite.yaml in ``out_dir``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    report["facts"]["figures"] = figures(report, out_dir)
    (out_dir / "scorecard.json").write_text(json.dumps(report, indent=2, allow_nan=False,
                                                       default=_json_default))  # fmt: skip
    (out_dir / "scorecard.md").write_text(markdown(report))
    (out_dir / "suite.yaml").write_text(yaml.safe_dump(suite_source, sort_keys=False))


def _json_default(value: Any) -> Any:
    if hasattr(value, "item"):
        return value.item()
    raise TypeError(f"not JSON serializable: {value!r}")
