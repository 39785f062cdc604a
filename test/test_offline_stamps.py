"""Offline bags are stamped like a recording (wall clock at start, unless --start-ns)
and named like the node (frames from the namespace).

``gearbox-sim generate`` and ``gearbox-sim sweep`` through their command lines;
the stamps are read back from the bags with rosbags.
"""

from __future__ import annotations

import subprocess
import sys
import time
from dataclasses import asdict
from pathlib import Path

from gearbox_sim_ros.cli import main as gearbox_sim
from gearbox_sim_ros.recording.reading import read_custom_data, read_messages
from gearbox_sim_ros.recording.sweep import grid_cases, run_case
from gearbox_sim_ros.session import SessionOptions

FS = 51200.0


def _accel_stamps(bag: Path) -> list[int]:
    return [
        m.message.header.stamp.sec * 1_000_000_000 + m.message.header.stamp.nanosec
        for m in read_messages(bag)
        if m.topic == "/gearbox/accel"
    ]


def test_generate_stamps_from_the_wall_clock_by_default_and_from_start_ns_when_given(tmp_path):
    before = time.time_ns()
    assert gearbox_sim(["generate", "--duration", "0.2", "--out", str(tmp_path / "now"),
                        "--quiet"]) == 0  # fmt: skip
    after = time.time_ns()
    stamps = _accel_stamps(tmp_path / "now")
    assert len(stamps) == 2
    # sample 0 is "when the bag started" (not 1970), and the metadata says the same
    assert before <= stamps[0] <= after
    assert read_custom_data(tmp_path / "now")["gearbox_sim.start_ns"] == str(stamps[0])
    assert stamps[1] - stamps[0] == round(5120 * 1e9 / FS)

    start = 1_700_000_000_000_000_000
    assert gearbox_sim(["generate", "--duration", "0.2", "--out", str(tmp_path / "fixed"),
                        "--start-ns", str(start), "--quiet"]) == 0  # fmt: skip
    assert _accel_stamps(tmp_path / "fixed") == [start, start + round(5120 * 1e9 / FS)]


def test_sweep_stamps_each_case_from_the_wall_clock_or_from_start_ns(tmp_path):
    def sweep(out: Path, *extra: str) -> None:
        result = subprocess.run(
            [sys.executable, "-m", "gearbox_sim_ros.cli", "sweep", "--out", str(out),
             "--duration", "0.1", "--spall-width-mm", "0", "--workers", "1",
             "--no-progress", *extra],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert result.returncode == 0, result.stderr

    before = time.time_ns()
    sweep(tmp_path / "now")
    after = time.time_ns()
    (bag,) = [p for p in (tmp_path / "now").iterdir() if p.is_dir()]
    assert before <= _accel_stamps(bag)[0] <= after, (before, _accel_stamps(bag), after)
    # --start-ns reaches every case's generation (run_case is what each worker runs)
    (case,) = grid_cases({"spall_width_mm": [0.0]})
    job = {"case": asdict(case), "out": str(tmp_path / "fixed"), "duration": 0.1,
           "config_path": None, "options": asdict(SessionOptions()), "split_duration": 0.0,
           "split_size_bytes": 0, "compression": None, "start_ns": 42}  # fmt: skip
    assert run_case(job)["status"] == "complete"
    assert _accel_stamps(tmp_path / "fixed" / case.id)[0] == 42


def test_generate_in_a_namespace_names_the_frames_as_the_node_would(tmp_path):
    bag = tmp_path / "ns"
    assert gearbox_sim(["generate", "--duration", "0.1", "--out", str(bag), "--namespace",
                        "/line1", "--start-ns", "0", "--quiet"]) == 0  # fmt: skip
    msgs = {m.topic: m.message for m in read_messages(bag)}
    assert list(msgs["/line1/gearbox/accel"].channel_frames)[0] == "line1/gearbox/sensor1"
    tf = msgs["/tf_static"]  # absolute, as tf2 publishes it, whatever the namespace
    assert {t.header.frame_id for t in tf.transforms} == {"line1/gearbox"}
    assert "line1/gearbox/sensor2" in {t.child_frame_id for t in tf.transforms}
