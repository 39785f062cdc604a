"""The ``cm-benchmark`` sweep: a ready condition-monitoring benchmark dataset.

Healthy, plus each fault type the model has (tooth spall, shaft-1 crack) at
three severities, each at three speeds and three loads, with several noise
seeds. What it does not have yet: the realistic baseline (manufacturing
errors such as pitch and profile errors, run-out, and realistic sensor noise)
does not exist in the model; until it does, every case carries white
accelerometer noise of :data:`NOISE_STD` so that the seeds give distinct
signals (without noise the seed changes nothing and the "seeds" would be
copies of one another).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

from .sweep import PAPER_SPALL_MM, Case

SPEEDS_RPM = (1000.0, 1500.0, 2000.0)
LOADS_NM = (10.0, 20.0, 40.0)
#: spall severities: the paper's 2 mm long, 1 mm deep spall at three widths (Fig. 17's)
SPALL_WIDTHS_MM = (10.0, 20.0, 40.0)
#: crack severities: central angle of the crack front (Fig. 17's)
CRACK_ANGLES_DEG = (30.0, 60.0, 90.0)
SEEDS = (0, 1, 2)
#: m/s^2 of white noise on each accelerometer, ~1-5 % of the healthy RMS (0.5-1.7 m/s^2)
NOISE_STD = 0.02


def fault_variants() -> list[tuple[str, dict[str, float], dict[str, object]]]:
    """(id part, live values, labels) of healthy and every fault at every severity."""
    variants: list[tuple[str, dict[str, float], dict[str, object]]] = [
        ("healthy", {}, {"fault_type": "healthy", "severity": 0})
    ]
    for level, width in enumerate(SPALL_WIDTHS_MM, start=1):
        values = {**PAPER_SPALL_MM, "spall_width_mm": width}
        variants.append((f"spall-w{width:g}mm", values, {"fault_type": "spall", "severity": level}))
    for level, angle in enumerate(CRACK_ANGLES_DEG, start=1):
        variants.append(
            (f"crack-{angle:g}deg", {"crack_angle_deg": angle},
             {"fault_type": "crack", "severity": level})
        )  # fmt: skip
    return variants


def cm_benchmark_cases(seeds: Sequence[int] | None = None) -> list[Case]:
    """Every case of the benchmark: variants x speeds x loads x seeds (189 by default)."""
    cases = []
    seeds = tuple(seeds) if seeds else SEEDS
    product = itertools.product(fault_variants(), SPEEDS_RPM, LOADS_NM, seeds)
    for i, ((name, values, labels), speed, load, seed) in enumerate(product):
        case_values = {
            **values, "speed_rpm": speed, "load_torque_nm": load, "noise_std": NOISE_STD
        }  # fmt: skip
        case_id = f"{i:03d}_{name}_{speed:g}rpm_{load:g}Nm_seed-{seed}"
        cases.append(Case(case_id, case_values, seed, labels=dict(labels)))
    return cases
