"""The model's command line: ``gearbox-sim tvms`` and ``gearbox-sim simulate``."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gearbox_sim_ros.cli import main


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_tvms_json_reports_inputs_and_stiffness(capsys, tmp_path):
    table = tmp_path / "k.csv"
    code, out, _ = _run(capsys, "tvms", "--json", "--csv", str(table))
    assert code == 0
    result = json.loads(out)
    assert result["contact_ratio"] == pytest.approx(1.68814, abs=1e-5)
    assert 6.5e8 <= result["mean_stiffness"] <= 1.0e9
    assert result["min_stiffness"] < result["mean_stiffness"] < result["max_stiffness"]
    assert result["inputs"]["gears"]["pinion"]["teeth"] == 25
    assert result["inputs"]["bore_radius"] == {"pinion": 0.0125, "gear": 0.0125}
    assert result["inputs"]["material"]["youngs_modulus"] == 206.8e9
    with table.open() as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["pinion_angle_rad", "mesh_stiffness_n_per_m"]
    k = np.array([float(r[1]) for r in rows[1:]])
    assert len(k) == result["points"] == 25 * 200
    assert k.mean() == pytest.approx(result["mean_stiffness"], rel=1e-6)


def test_tvms_spall_lowers_the_minimum(capsys):
    _, healthy, _ = _run(capsys, "tvms", "--json")
    _, spalled, _ = _run(
        capsys, "tvms", "--json", "--spall-width-mm", "50", "--spall-position-mm", "-1",
        "--spall-position-reference", "pitch",
    )
    h, s = json.loads(healthy), json.loads(spalled)
    assert s["inputs"]["fault"]["width"] == pytest.approx(0.05)
    assert s["min_stiffness"] < h["min_stiffness"]
    assert s["mean_stiffness"] < h["mean_stiffness"]


def test_simulate_writes_npz_and_json_summary(capsys, tmp_path):
    out_file = tmp_path / "run.npz"
    code, out, _ = _run(
        capsys, "simulate", "--duration", "0.2", "--spall-width-mm", "20", "--out",
        str(out_file), "--json",
    )  # fmt: skip
    assert code == 0
    summary = json.loads(out)
    data = np.load(out_file)
    assert float(data["sample_rate"]) == 51200.0
    for name in ("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y", "mesh_force",
                 "mesh_stiffness", "transmission_error", "pinion_angle", "tacho"):  # fmt: skip
        assert data[name].shape == (10240,)
    assert summary["rms"]["sensor1_x"] == pytest.approx(np.sqrt(np.mean(data["sensor1_x"] ** 2)))
    assert summary["mean_mesh_force_n"] == pytest.approx(567.6, rel=0.02)
    assert summary["characteristic_frequencies_hz"]["gmf"] == pytest.approx(625.0)
    assert summary["fault"]["spall"]["width"] == pytest.approx(0.02)
    # the model's own rate, whatever is published: 51.2 kHz is half of it
    assert summary["model_rate_hz"] == 102400.0
    assert summary["resampling_up_down"] == [1, 2]
    assert summary["integration_scheme"] == "rk4"


def test_simulate_json_names_lawsons_scheme_and_its_rate(capsys, tmp_path):
    config = tmp_path / "lawson.yaml"
    config.write_text("numerics:\n  scheme: lawson\n")
    code, out, _ = _run(capsys, "simulate", "--config", str(config), "--duration", "0.05",
                        "--json")  # fmt: skip
    assert code == 0
    summary = json.loads(out)
    assert summary["integration_scheme"] == "lawson"
    assert summary["model_rate_hz"] == 76800.0  # 1.2 x 51.2 kHz, a multiple of 25.6 kHz
    assert summary["resampling_up_down"] == [2, 3]


def test_simulate_json_names_the_resampling_at_another_rate(capsys):
    code, out, _ = _run(capsys, "simulate", "--duration", "0.05", "--sample-rate", "32000",
                        "--json")  # fmt: skip
    assert code == 0
    summary = json.loads(out)
    assert summary["samples"] == 1600
    assert summary["model_rate_hz"] == 102400.0
    assert summary["resampling_up_down"] == [5, 16]
    assert 0.0 < summary["filter_delay_s"] < 1e-3


def test_simulate_refuses_a_rate_without_a_small_ratio_in_one_line(capsys):
    code, out, err = _run(capsys, "simulate", "--duration", "0.05", "--sample-rate", "30000.5")
    assert code == 2
    assert err.strip().count("\n") == 0 and "Traceback" not in err
    assert "signal.sample_rate = 30000.5 is out of range for this model" in err
    assert "nearest: 30000, 30001 Hz" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        # the command line's live parameters are checked in their own (the flags') units
        (["simulate", "--duration", "0.1", "--speed-rpm", "0"],
         "speed_rpm = 0.0 is out of range: allowed 1 <= value <= 20000 rpm"),
        (["simulate", "--duration", "0.1", "--spall-width-mm", "70"],
         "spall_width_mm = 70.0 is out of range: allowed 0 <= value <= 50 mm"),
        (["simulate", "--duration", "0.1", "--crack-angle-deg", "-5"],
         "crack_angle_deg = -5.0 is out of range: allowed 0 <= value <= 180 deg"),
        (["simulate", "--duration", "-1"], "--duration = -1.0 is out of range"),
        (["tvms", "--spall-length-mm", "-2"],
         "spall_length_mm = -2.0 is out of range: allowed 0 <= value <= 20 mm"),
    ],
)
def test_bad_input_is_rejected_with_a_clear_message(capsys, argv, message):
    code, _, err = _run(capsys, *argv)
    assert code == 2
    assert message in err and "out of range" in err


def test_installed_console_script_runs():
    script = Path(sys.executable).parent / "gearbox-sim"  # as installed by scripts/setup.sh
    result = subprocess.run([str(script), "tvms"], capture_output=True, text=True)
    assert result.returncode == 0
    assert "contact ratio 1.68814" in result.stdout


def test_simulate_is_the_realistic_gearbox_unless_ideal(capsys):
    # default: pitch errors and runout drawn within ISO 1328 grade 6 from seed 0, sensor noise
    code, out, _ = _run(capsys, "simulate", "--duration", "0.05", "--manufacturing-seed", "4",
                        "--json")  # fmt: skip
    assert code == 0
    made = json.loads(out)["manufacturing"]
    assert made["ideal"] is False and made["seed"] == 4 and made["accuracy_grade"] == 6
    (pair,) = made["pairs"]
    assert len(pair["pinion_pitch"]) == 25 and len(pair["gear_pitch"]) == 53
    assert 0 < max(abs(v) for v in pair["pinion_pitch"]) < 27e-6  # inside F_pT
    assert json.loads(out)["noise_std"] == 1.5e-3
    code, out, _ = _run(capsys, "simulate", "--duration", "0.05", "--ideal", "--noise-std", "0",
                        "--json")  # fmt: skip
    assert code == 0
    ideal = json.loads(out)["manufacturing"]
    assert ideal["ideal"] is True and not any(ideal["pairs"][0]["pinion_pitch"])
    assert ideal["pairs"][0]["gear_eccentricity"] == 0.0


def test_accuracy_grade_out_of_range_is_one_line(capsys):
    code, _, err = _run(capsys, "simulate", "--duration", "0.05", "--accuracy-grade", "0")
    assert code == 2
    assert "manufacturing.accuracy_grade = 0 is out of range: allowed 1 <= value <= 11" in err
