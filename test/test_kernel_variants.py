"""The kernel without the bearings' defect law (assemble.generate_source).

While no bearing defect is active, a simulator runs the kernel whose bearings
take the healthy law alone; it switches to the kernel with the defect law when
a defect is set, and back. The two must give the same samples bit for bit
whenever no defect is active, so that when the switch happens (at
construction, on a live change, in a scenario's step) changes nothing, and
live and offline runs stay identical.
"""

from __future__ import annotations

import numpy as np
import pytest

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model.assemble import generate_source, kernel_for
from gearbox_sim_ros.model.drivetrain import describe

DEFECT = {"kind": "outer", "width": 1e-3, "depth": 0.1e-3}
SPALL = {"length": 2e-3, "width": 20e-3, "depth": 1e-3}


def _forced(sim: GearboxSimulator, defect_law: bool) -> None:
    """Run ``sim`` on the given kernel of its topology from now on (for the test)."""
    sim._kernel = kernel_for(sim.description, defect_law, sim.config.numerics.event_substeps)


@pytest.mark.parametrize(
    "config",
    [GearboxConfig(), GearboxConfig().paper_ideal().with_spall(**SPALL),
     GearboxConfig().with_crack(angle_deg=60.0)],
    ids=["realistic", "ideal spalled", "cracked"],
)  # fmt: skip
def test_both_kernels_give_the_same_samples_while_no_defect_is_active(config):
    lean = GearboxSimulator(config, warmup=0.0)
    assert lean._kernel.defect_law is False
    full = GearboxSimulator(config, warmup=0.0)
    _forced(full, True)
    a, b = lean.advance(4096, record_states=True), full.advance(4096, record_states=True)
    for name in ("accel", "mesh_force", "transmission_error", "states"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_the_lean_kernel_has_no_defect_law_and_the_same_arguments():
    d = describe(GearboxConfig())
    lean, _ = generate_source(d, defect_law=False)
    full, _ = generate_source(d, defect_law=True)
    assert "slip_offset" not in lean and "tables[5]" not in lean
    assert "tables[5]" in full
    signature = [line for line in full.splitlines() if line.startswith("def advance(")]
    assert signature and signature[0] in lean.splitlines()


def test_a_live_defect_switches_kernels_without_a_seam():
    """Healthy, then a defect, then healthy again, in chunks: the same samples as
    one simulator that ran the kernel with the defect law throughout."""
    config = GearboxConfig()
    defect = config.with_bearing_defect(**DEFECT)
    switching = GearboxSimulator(config, warmup=0.0)
    reference = GearboxSimulator(config, warmup=0.0)
    _forced(reference, True)
    kernels = []
    pieces = {"switching": [], "reference": []}
    for step_config in (config, defect, config):
        for name, sim in (("switching", switching), ("reference", reference)):
            sim.reconfigure(step_config)
            if name == "reference":
                _forced(sim, True)
            pieces[name].append(sim.advance(2048).accel)
        kernels.append(switching._kernel.defect_law)
    assert kernels == [False, True, False]
    np.testing.assert_array_equal(np.concatenate(pieces["switching"]),
                                  np.concatenate(pieces["reference"]))  # fmt: skip
    # and the defect did act: the defective piece differs from a healthy run
    healthy = GearboxSimulator(config, warmup=0.0).run(3 * 2048 / config.signal.sample_rate)
    assert not np.allclose(healthy.accel[2048:4096], pieces["switching"][1])
