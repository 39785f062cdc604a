"""``gearbox_fleet``: several gearboxes in one process, observed from this one.

One fleet process of 2 gearboxes from the entry point, with the default
parameter file and a per-gearbox one: gearbox_01 has the paper's spall and
records. What must hold: each gearbox publishes in its own namespace, with its
own fault and its own seed; the recording gearbox's bag (read back with the
mcap reader) holds its own topics only; SIGINT ends the fleet with exit 0 and
the per-gearbox summary.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import yaml
from gearbox_sim_msgs.msg import FaultState, GearboxDescription
from mcap.reader import make_reader
from test_sim_node import PARAMS, Observer, stop_node  # noqa: I001 - the shared node helpers

from gearbox_sim_ros.ros.environment import ros_environment
from gearbox_sim_ros.ros.fleet import fleet_seeds, kernel_slots
from gearbox_sim_ros.ros.qos import latched_qos

FLEET_EXE = Path(sys.executable).parent / "gearbox_fleet"
NAMESPACES = ("/gearbox_00", "/gearbox_01")

pytestmark = pytest.mark.timeout(150)


def _write_params(path: Path, bags: Path) -> None:
    path.write_text(
        yaml.safe_dump({
            "/**": {"ros__parameters": {
                "allowed_directories": [tempfile.gettempdir()],
                "noise_std": 0.5,
                # sample 0 only once the observer is there (contiguous from 0 below)
                "wait_for_subscribers": 1,
            }},
            "/gearbox_01/gearbox_sim": {"ros__parameters": {
                "spall_length_mm": 2.0, "spall_width_mm": 20.0, "spall_depth_mm": 1.0,
                "record": True, "record_directory": str(bags),
            }},
        })
    )  # fmt: skip


def test_fleet_seeds_follow_the_files(tmp_path):
    """Own key wins; the others get the common seed plus their index."""
    common = tmp_path / "common.yaml"
    common.write_text("/**:\n  ros__parameters:\n    seed: 10\n")
    own = tmp_path / "own.yaml"
    own.write_text("/gearbox_02/gearbox_sim:\n  ros__parameters:\n    seed: 99\n")
    names = ["/gearbox_00", "/gearbox_01", "/gearbox_02"]
    assert fleet_seeds([str(common), str(own)], names) == [10, 11, None]
    assert fleet_seeds([], names) == [0, 1, 2]


def test_the_fleet_runs_as_many_kernels_at_once_as_it_has_cores():
    slots = kernel_slots()
    cores = len(os.sched_getaffinity(0))
    assert all(slots.acquire(blocking=False) for _ in range(cores))
    assert not slots.acquire(blocking=False)


def test_fleet_rejects_a_bad_count():
    proc = subprocess.run(
        [str(FLEET_EXE), "--count", "0"], env=ros_environment(), capture_output=True, text=True,
        timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2
    assert "--count = 0 is out of range: allowed 1..64" in proc.stderr


def test_two_gearboxes_in_one_process(tmp_path):
    bags = tmp_path / "bags01"
    params = tmp_path / "fleet.yaml"
    _write_params(params, bags)
    summary = tmp_path / "summary.json"
    observer = Observer()
    faults: dict[str, list[FaultState]] = {ns: [] for ns in NAMESPACES}
    descriptions: dict[str, list[GearboxDescription]] = {ns: [] for ns in NAMESPACES}
    for ns in NAMESPACES:
        observer.subscribe_chunks(f"{ns}/gearbox/accel")
        observer.node.create_subscription(
            FaultState, f"{ns}/gearbox/fault_state", faults[ns].append, latched_qos()
        )
        observer.node.create_subscription(
            GearboxDescription, f"{ns}/gearbox/description", descriptions[ns].append,
            latched_qos(),
        )  # fmt: skip
    proc = subprocess.Popen(
        [str(FLEET_EXE), "--count", "2", "--summary", str(summary), "--ros-args",
         "--params-file", str(PARAMS), "--params-file", str(params)],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        observer.spin_until(
            lambda: all(len(observer.chunks[f"{ns}/gearbox/accel"]) >= 5 for ns in NAMESPACES)
            and all(faults[ns] and descriptions[ns] for ns in NAMESPACES)
            or proc.poll() is not None,
            90.0, "5 chunks, the fault state and the description of each gearbox",
        )  # fmt: skip
        assert proc.poll() is None, stop_node(proc)
    finally:
        code, _, err = stop_node(proc, signal.SIGINT)
        observer.close()
    assert code == 0, err

    # each its own fault ...
    assert faults["/gearbox_00"][-1].label == "healthy"
    assert faults["/gearbox_01"][-1].label.startswith("spall 2.0x20.0x1.0mm")
    # ... its own seed (the default file's /** seed 0, plus the index) ...
    seeds = [yaml.safe_load(descriptions[ns][-1].config_yaml)["signal"]["seed"]
             for ns in NAMESPACES]  # fmt: skip
    assert seeds == [0, 1]
    # ... its own frames and contiguous samples
    for ns in NAMESPACES:
        chunks = [m for _, m in observer.chunks[f"{ns}/gearbox/accel"]]
        assert chunks[0].header.frame_id == f"{ns[1:]}/gearbox"
        starts = [m.first_sample_index for m in chunks]
        assert starts == list(range(0, 5120 * len(starts), 5120))

    # ... and its own recording: gearbox_01's bag holds gearbox_01's topics only
    (bag,) = bags.iterdir()
    files = sorted(bag.glob("*.mcap"))
    assert files
    counts: dict[str, int] = {}
    for path in files:
        with path.open("rb") as f:
            reader = make_reader(f)
            for _, channel, _ in reader.iter_messages():
                counts[channel.topic] = counts.get(channel.topic, 0) + 1
    gearbox_topics = {t for t in counts if t.startswith("/gearbox_")}
    assert gearbox_topics and all(t.startswith("/gearbox_01/") for t in gearbox_topics)
    assert counts["/gearbox_01/gearbox/accel"] >= 5
    assert counts["/gearbox_01/gearbox/fault_state"] >= 1

    report = json.loads(summary.read_text())
    assert [g["node"] for g in report["gearboxes"]] == [f"{ns}/gearbox_sim" for ns in NAMESPACES]
    for item in report["gearboxes"]:
        assert item["chunks"] >= 5
    assert "/gearbox_01/gearbox_sim: " in err and " chunks, " in err
