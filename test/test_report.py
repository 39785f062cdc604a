"""``gearbox-sim report`` in quick mode: every figure and a verdict per finding."""

from __future__ import annotations

import argparse
import re

import pytest

from gearbox_sim_ros import cli
from gearbox_sim_ros.commands import report as report_command
from gearbox_sim_ros.report import FIGURES, FINDINGS
from gearbox_sim_ros.report.markdown import verdict_line

GRAVITY = 9.81
VERDICTS = ("agrees", "partly agrees", "disagrees", "not compared")


def _run_command(argv: list[str]) -> int:
    # the parser cli.py builds, restricted to this subcommand (other subcommands may
    # need optional dependencies that have nothing to do with the report)
    parser = argparse.ArgumentParser()
    report_command.register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)


def test_report_is_registered_in_the_cli():
    assert "report" in cli.COMMANDS


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    assert _run_command(["report", "--out", str(out), "--quick", "--workers", "2"]) == 0
    return out


def test_quick_report_writes_every_figure(quick_report):
    for name in FIGURES:
        path = quick_report / name
        assert path.is_file(), name
        # a real PNG with content, not an empty canvas
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size > 20_000, name


def test_quick_report_has_a_verdict_per_finding(quick_report):
    text = (quick_report / "report.md").read_text(encoding="utf-8")
    lines = re.findall(r"^\*\*Verdict \((.+?)\): (.+?)\.\*\*$", text, flags=re.MULTILINE)
    assert len(lines) == len(FINDINGS)
    assert {v for _, v in lines} <= set(VERDICTS)
    for figure in ("Fig 7", "Fig 8", "Fig 9", "Fig 10", "Figs 14–15", "Fig 16", "Fig 17"):
        assert figure in {f for f, _ in lines}
    # every figure the report writes is shown in it
    for name in FIGURES:
        assert f"]({name})" in text, name


def test_verdict_line_format_matches_what_the_test_searches():
    class Stub:
        figure, verdict = "Fig 99", "agrees"

    assert re.fullmatch(r"\*\*Verdict \((.+?)\): (.+?)\.\*\*", verdict_line(Stub()))


@pytest.mark.parametrize("workers", [1, 2])
def test_a_case_the_model_refuses_is_an_error_not_a_point(workers):
    """Issue 8 item 11: 5000 N m bends the shaft by 0.7 mm, which the model
    refuses; the report stops with that reason and the case's name (also from
    a worker process) instead of plotting whatever came out."""
    from gearbox_sim_ros.model import ConfigError
    from gearbox_sim_ros.report import studies

    cases = [studies.StudyCase("healthy", 0.05), studies.StudyCase("heavy", 0.05, load_nm=5000.0)]
    with pytest.raises(ConfigError) as error:
        studies.run_cases(cases, workers=workers)
    message = str(error.value)
    assert message.startswith("report case heavy: operating.load_torque = 5000.0")
    assert "static shaft" in message and "\n" not in message


def test_atlas_judges_each_fault_against_the_healthy_spread():
    """Healthy values 1, 2, 3 (mean 2, sd 1): a fault mean of 5.5 exceeds mean + 3 sd, 4.5
    does not; NA4 uses the healthy seeds' mean residual variance."""
    from gearbox_sim_ros.report import atlas
    from gearbox_sim_ros.report.studies import CaseResult, StudyCase

    plan = atlas.AtlasPlan(duration=0.1, seeds=(0, 1, 2), widths=(), lengths=(),
                           crack_angles=(60.0,))  # fmt: skip
    keys = [c.key for c in atlas.atlas_cases(plan)]
    assert keys == [f"atlas_{k}_s{s}" for s in (0, 1, 2)
                    for k in ("healthy", "paper_spall", "crack60")]  # fmt: skip

    def metrics(value: float, var: float = 1.0) -> dict[str, float]:
        m = {name: value for name in atlas.INDICATORS}
        m.update(sb_minus1=0.0, sb_plus1=value, residual_var=var, residual_m4=value * var**2)
        return m

    results = {}
    for s, (h, spall, crack) in enumerate([(1.0, 5.0, 4.0), (2.0, 5.5, 4.5), (3.0, 6.0, 5.0)]):
        for key, value in (("healthy", h), ("paper_spall", spall), ("crack60", crack)):
            results[f"atlas_{key}_s{s}"] = CaseResult(StudyCase(key, 0.1), metrics(value, 2.0))
    result = atlas.assess(plan, results)
    assert result.healthy_mean["rms"] == 2.0 and result.healthy_sd["rms"] == 1.0
    spall, crack = result.rows
    assert spall.detected["rms"] and spall.z["rms"] == 3.5 and spall.seeds_above["rms"] == 2
    assert not crack.detected["rms"] and crack.seeds_above["rms"] == 0
    # sideband energy: the two first sidebands' squares summed (here only GMF + f_r1)
    assert result.healthy_mean["sideband_energy"] == (1 + 4 + 9) / 3
    # NA4 = m4 / (healthy mean residual variance)^2 = value here
    assert spall.mean["na4"] == 5.5
    table = atlas.markdown_table(result)
    assert "| healthy, mean ± sd over 3 seeds | 2 ± 1 |" in table
    assert "**5.5 (z +3.5; 2/3)**" in table and "| crack 60° | 4.5 (z +2.5; 0/3) |" in table


def test_atlas_tells_which_indicator_catches_each_family_first():
    """Issue 11 item 7: per family of faults in rising severity, the mildest size an
    indicator catches. Healthy 1, 2, 3 (threshold 5): outer-race 0.5/1/2 mm at 4, 6, 9
    on RMS and 2, 2, 7 on the BPFO line: RMS first catches 1 mm, BPFO 2 mm, the rest
    nothing; the case files hold the bearing defect as FaultConfig sets it."""
    from gearbox_sim_ros.report import atlas
    from gearbox_sim_ros.report.studies import CaseResult, StudyCase

    outer = tuple(f for f in atlas.new_faults() if f[2] == "bearing outer")
    assert [f[0] for f in outer] == ["outer0.5", "outer1", "outer2"]
    plan = atlas.AtlasPlan(duration=0.1, seeds=(0, 1, 2), widths=(), lengths=(),
                           crack_angles=(), others=outer)  # fmt: skip
    assert plan.families() == {"bearing outer": ["outer0.5", "outer1", "outer2"]}
    config = next(c for c in atlas.atlas_cases(plan) if c.key == "atlas_outer1_s2").config()
    bearing = config.fault.bearing
    assert (bearing.kind, bearing.width, bearing.depth, bearing.bearing) == ("outer", 1e-3,
                                                                             0.2e-3, 1)
    assert config.manufacturing.seed == 2 and not config.manufacturing.ideal

    def metrics(rms: float, bpfo: float) -> dict[str, float]:
        m = {name: 0.0 for name in atlas.INDICATORS}
        m.update(rms=rms, env_bpfo=bpfo, sb_minus1=0.0, sb_plus1=0.0, residual_var=1.0,
                 residual_m4=1.0)  # fmt: skip
        return m

    # offsets from each seed's healthy value (the paper's spall is always in the atlas)
    values = {"healthy": (0.0, 0.0), "paper_spall": (0.0, 0.0), "outer0.5": (2.0, -1.0),
              "outer1": (4.0, -1.0), "outer2": (7.0, 5.0)}  # fmt: skip
    results = {f"atlas_{key}_s{s}": CaseResult(StudyCase(key, 0.1), metrics(h + dr, h + db))
               for key, (dr, db) in values.items() for s, h in enumerate((1.0, 2.0, 3.0))}
    first = atlas.first_detections(atlas.assess(plan, results))
    assert first["bearing outer"]["rms"] == "outer race 1 mm"
    assert first["bearing outer"]["env_bpfo"] == "outer race 2 mm"
    assert first["bearing outer"]["kurtosis"] is None
    table = atlas.first_detection_table(atlas.assess(plan, results))
    assert "| bearing outer (outer race 0.5 mm, outer race 1 mm, outer race 2 mm) | " \
           "outer race 1 mm | — |" in table


def test_quick_report_runs_table_iv_on_the_rig_and_the_atlas(quick_report):
    text = (quick_report / "report.md").read_text(encoding="utf-8")
    # the rig's own frequencies, computed from config/test_rig.yaml, match Table IV
    assert re.search(r"\| the rig's characteristic frequencies \(Table IV\) \| shaft 1 \(motor, "
                     r"1200 rpm\) 20\.00 Hz \(paper 20\);.*GMF stage 2 \(25/53\) 294\.87 Hz "
                     r"\(paper 294\.87\) \| holds \|", text)  # fmt: skip
    # on the realistic rig, whose pairs lose contact at 20 N m, the 60 deg crack on
    # shaft 2 does not raise its f_r line (measured in quick mode: 1.5 -> 1.07 m/s²,
    # -2.9 dB; with noise only, before the per-pair mesh, it was +46 dB)
    assert re.search(r"\| crack 60°: the envelope line at the second shaft's f_r rises \| line "
                     r"at f_r2 = 11\.79 Hz: .* dB re the healthy rig.* \| does not hold \|",
                     text)  # fmt: skip
    # the spall runs on the second pair's gear, judged on the second shaft's f_r line
    assert re.search(r"\| spall 2 × 10 × 1 mm on the second pair's gear: the envelope line at "
                     r"the second shaft's f_r rises \| line at f_r2 = 11\.79 Hz: .* dB re the "
                     r"healthy rig", text)  # fmt: skip
    # and the report says where the model puts it: shaft 3's lines, from the error-free rig
    assert "the model puts a gear spall's lines at f_r3" in text
    # the atlas: healthy spread over the quick plan's 2 seeds, the paper spall and crack rows
    assert "| healthy, mean ± sd over 2 seeds |" in text
    assert "| paper spall 2×20×1 mm |" in text and "| crack 60° |" in text
    # fault lines against the realistic baseline, in dB, never "× healthy"
    assert "dB re the realistic healthy gearbox's mean" in text
    assert "× healthy" not in text


#: Issue 10 item 10: every claim's status in the quick report, pinned so that no
#: verdict changes silently. A change here must come with the report's reason for
#: it (each "does not hold" has its physical reason in the report's *Why*), and the
#: README's table of the report's verdicts changes with it.
PINNED_STATUSES = {
    "Fig 7": [
        ("the stiffness drops once per pinion revolution", "holds"),
        ("the mesh force rises (while the spalled tooth is in contact)", "does not hold"),
    ],
    "Fig 8": [
        ("bearing 1: each ball's load rises and falls, the balls in turn", "holds"),
        ("bearing 2: each ball's load rises and falls, the balls in turn", "holds"),
    ],
    "Fig 9": [
        ("a spall gives impulses every 1/f_r1", "holds"),
        ("the spectrum is dominated by GMF and its harmonics", "holds"),
        ("sidebands at GMF ± k·f_r1", "holds"),
        (
            "the envelope f_r1 line is far above the healthy one (the paper's perfect gearbox)",
            "holds",
        ),
        ("the envelope f_r1 line is far above the healthy one on a real gearbox", "does not hold"),
    ],
    "Fig 10": [
        ("a shaft crack gives more sidebands around GMF", "holds weakly"),
        ("the envelope f_r1 line goes up (the paper's perfect gearbox)", "holds"),
        ("the envelope f_r1 line goes up on a real gearbox", "does not hold"),
    ],
    "Figs 14–15": [
        ("stiffness RMS falls as the spall length grows", "holds weakly"),
        ("stiffness RMS falls as the spall width grows", "holds"),
        ("vibration RMS rises in general with length", "holds"),
        ("vibration RMS rises in general with width", "holds"),
        ("f_r1 envelope line rises in general with length", "holds"),
        ("f_r1 envelope line rises in general with width", "holds"),
        ("the rise is not linear", "holds"),
    ],
    "Fig 16": [
        ("vibration RMS rises in general with the crack angle", "holds"),
        ("f_r1 envelope line rises in general with the crack angle", "holds"),
        ("a dip near 30°", "does not hold"),
    ],
    "Fig 17": [
        ("RMS rises a little across the grid", "does not hold"),
        ("the f_r1 line is no longer monotone for wide spalls and large cracks", "does not hold"),
    ],
    "Table IV (experiment)": [
        ("the rig's characteristic frequencies (Table IV)", "holds"),
        ("crack 60°: the envelope line at the second shaft's f_r rises", "does not hold"),
        ("crack 60°: its harmonics rise (2 f_r)", "holds weakly"),
        ("crack 60°: its harmonics rise (3 f_r)", "holds weakly"),
        # the spall on the 53-tooth gear: within 0.1 dB on every line (the realistic rig's
        # own lines are 40 times the spall's); "holds weakly" is the rule's any rise
        (
            "spall 2 × 10 × 1 mm on the second pair's gear: the envelope line at the second "
            "shaft's f_r rises",
            "holds weakly",
        ),
        ("spall on the gear: its harmonics rise (2 f_r)", "holds weakly"),
        ("spall on the gear: its harmonics rise (3 f_r)", "does not hold"),
        (
            "spall on the gear (not in the paper): the envelope line at the spalled gear's own "
            "shaft rate (shaft 3) rises",
            "holds weakly",
        ),
    ],
}


def _claim_statuses(text: str) -> dict[str, list[tuple[str, str]]]:
    statuses = {}
    for section in re.split(r"^## ", text, flags=re.MULTILINE)[1:]:
        rows = re.findall(
            r"^\| (.+?) \| .+ \| (holds|holds weakly|does not hold|not compared) \|$",
            section, flags=re.MULTILINE,
        )  # fmt: skip
        if rows:
            statuses[section.splitlines()[0]] = rows
    return statuses


def test_quick_report_claims_have_their_pinned_statuses(quick_report):
    text = (quick_report / "report.md").read_text(encoding="utf-8")
    assert _claim_statuses(text) == PINNED_STATUSES
