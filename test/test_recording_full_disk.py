"""A recording stopped by a full disk, and ``gearbox-sim recover SRC --out DST``.

The disk is a real 2 MB tmpfs (as in test_recording.py); where mounting is not
allowed, a real file-size limit on the writing process (EFBIG instead of
ENOSPC). The node records into it until the disk is full, keeps running, and
what it wrote is rebuilt elsewhere and read back with rosbags and mcap.
"""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from test_sim_node import Observer, stop_node  # noqa: I001 - the shared node helpers

from gearbox_sim_ros.recording.reading import read_messages
from gearbox_sim_ros.ros.environment import ros_environment

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent
LIMIT = 2 * 1024 * 1024

pytestmark = pytest.mark.timeout(180)


@pytest.fixture
def small_disk(tmp_path) -> Iterator[tuple[Path, int | None]]:
    """(directory, file-size limit or None): a 2 MB tmpfs, or a limit where mount fails."""
    mount = tmp_path / "small"
    mount.mkdir()
    result = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", f"size={LIMIT}", "tmpfs", str(mount)],
        capture_output=True, timeout=10, check=False,
    )  # fmt: skip
    if result.returncode != 0:
        yield mount, LIMIT
        return
    try:
        yield mount, None
    finally:
        subprocess.run(["umount", "-l", str(mount)], check=False)


def _cli(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(BIN / "gearbox-sim"), *argv], capture_output=True, text=True, timeout=120
    )


def _accel_indices(bag: Path) -> list[int]:
    return [m.message.first_sample_index for m in read_messages(bag) if m.topic.endswith("accel")]


def test_node_recording_stopped_by_a_full_disk_is_recovered_elsewhere(small_disk, tmp_path):
    disk, file_limit = small_disk
    ns = "/t_disk"

    def limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (file_limit, file_limit))

    proc = subprocess.Popen(
        [str(BIN / "gearbox_sim_node"), "--ros-args", "--params-file",
         str(REPO / "config" / "gearbox_sim_node.yaml"), "-r", f"__ns:={ns}",
         "-p", "record:=true", "-p", f"record_directory:={disk}",
         "-p", f"allowed_directories:=['{disk}']"],
        env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        preexec_fn=limit if file_limit else None,
    )  # fmt: skip
    observer = Observer()
    errors: list[str] = []

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            if s.hardware_id == f"{ns}/gearbox_sim" and s.name.endswith("recording"):
                if s.level == s.ERROR:
                    errors.append(s.message)

    observer.node.create_subscription(DiagnosticArray, "/diagnostics", on_diag, 10)
    observer.subscribe_chunks(f"{ns}/gearbox/accel")
    try:
        observer.spin_until(lambda: bool(errors), 90.0, "the recording to stop on a full disk")
        n = len(observer.chunks[f"{ns}/gearbox/accel"])
        observer.spin_until(
            lambda: len(observer.chunks[f"{ns}/gearbox/accel"]) >= n + 5, 30.0,
            "chunks after the recording stopped",
        )  # fmt: skip
    finally:
        observer.close()
        code, _, err = stop_node(proc, signal.SIGINT)
    assert code == 0, err
    (bag,) = [p for p in disk.iterdir() if p.name.startswith("gearbox_sim_")]
    cause = "no space left on device" if file_limit is None else "file too large"
    assert cause in errors[-1], errors[-1]
    assert f"gearbox-sim recover {bag} --out DIR" in errors[-1], errors[-1]
    # what the full disk left: the data only in the staged file, which readers cannot open
    (part,) = bag.glob(".part_*/*.mcap")
    with pytest.raises(Exception):  # noqa: B017 - any reader error: there is no summary
        list(read_messages(bag))
    before = {p: p.stat().st_size for p in bag.rglob("*") if p.is_file()}
    if file_limit is None:
        # in place there is no room: one line saying so and what to do, nothing changed
        result = _cli("recover", str(bag))
        assert result.returncode == 1, result
        assert "no space left on device" in result.stderr and "--out DIR" in result.stderr
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert {p: p.stat().st_size for p in bag.rglob("*") if p.is_file()} == before
    dst = tmp_path / "rebuilt"
    result = _cli("recover", str(bag), "--out", str(dst))
    assert result.returncode == 0, result.stderr
    assert "unfinished, rebuilt as rebuilt_0.mcap" in result.stdout, result.stdout
    assert {p: p.stat().st_size for p in bag.rglob("*") if p.is_file()} == before  # SRC kept
    # readable by both independent readers, contiguous, labelled
    indices = _accel_indices(dst)
    assert len(indices) >= 3
    assert indices == list(range(0, 5120 * len(indices), 5120))
    with AnyReader([dst]) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts[f"{ns}/gearbox/fault_state"] >= 1 and counts[f"{ns}/gearbox/description"] == 1
    meta = yaml.safe_load((dst / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["message_count"] == sum(counts.values())
    assert meta["relative_file_paths"] == ["rebuilt_0.mcap"]
    with open(dst / "rebuilt_0.mcap", "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count == sum(counts.values())
    assert os.path.getsize(part) > 0


def test_recover_out_refuses_a_non_empty_target_and_the_bag_itself(tmp_path):
    src = tmp_path / "src"
    result = _cli("generate", "--duration", "0.2", "--out", str(src), "--quiet")
    assert result.returncode == 0, result.stderr
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("x")
    for target, reason in ((tmp_path / "full", "exists already"), (src / "in", "inside the bag")):
        result = _cli("recover", str(src), "--out", str(target))
        assert result.returncode == 1 and reason in result.stderr, result
    result = _cli("recover", str(src), "--out", str(tmp_path / "copy"))
    assert result.returncode == 0, result.stderr
    assert "complete, kept as copy_0.mcap" in result.stdout
    assert _accel_indices(tmp_path / "copy") == _accel_indices(src)
