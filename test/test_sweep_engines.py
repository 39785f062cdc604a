"""Sweeps on the local pool and on Dask distributed: same bags, retries, atomic bags.

With a fixed ``start_ns`` (offline bags default to the wall clock at start,
as a recording would) the writer records no other clock, so the same case and
seed give the same files byte for byte whichever engine or worker ran them: the
tests compare
whole files (every MCAP file and metadata.yaml). Only the index differs, in
what was measured about the run (``elapsed_s``, ``worker``).
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import threading
import time
from pathlib import Path

import pytest

from gearbox_sim_ros.recording.dask_engine import DaskEngine
from gearbox_sim_ros.recording.sweep import STAGING_DIR, Case, run_sweep

# long enough (1 s of signal, ~0.1 s of work) for the kill test to catch a case mid-bag
DURATION = 1.0
START_NS = 1_700_000_000_000_000_000  # fixed stamps: the bags must be comparable
CASES = [
    Case("healthy", {}),
    Case("spall", {"spall_width_mm": 20.0}),
    Case("crack_noisy", {"crack_angle_deg": 60.0, "noise_std": 0.05}, seed=7),
    Case("noisy_seed3", {"noise_std": 0.05}, seed=3),
    Case(
        "scenario", {}, duration=0.5,
        scenario=[{"at": 0.2, "set": {"spall_length_mm": 2.0, "spall_width_mm": 20.0,
                                      "spall_depth_mm": 1.0}}],
    ),  # fmt: skip
]
RUN_FACTS = ("elapsed_s", "worker")  # measured about the run, not part of the data


def bag_digests(out: Path) -> dict[str, str]:
    """sha256 of every file of every case bag, by path relative to ``out``."""
    digests = {}
    for case in CASES:
        for path in sorted((out / case.id).rglob("*")):
            if path.is_file():
                digests[str(path.relative_to(out))] = hashlib.sha256(path.read_bytes()).hexdigest()
    return digests


def index_without_run_facts(out: Path) -> list[dict]:
    entries = json.loads((out / "index.json").read_text())["cases"]
    return [{k: v for k, v in e.items() if k not in RUN_FACTS} for e in entries]


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("local") / "ds"
    result = run_sweep(out, CASES, DURATION, start_ns=START_NS, workers=2, progress=False)
    assert not result.failed, result.failed
    return out


def test_dask_engine_writes_the_same_bags_as_the_local_pool(local_sweep, tmp_path):
    out = tmp_path / "ds"
    scratch = tmp_path / "scratch"  # worker-local directory: bags are copied, then renamed
    scratch.mkdir()
    result = run_sweep(
        out, CASES, DURATION, start_ns=START_NS, progress=False, engine=DaskEngine(workers=2),
        scratch=scratch,
    )
    assert not result.failed, result.failed
    reference = bag_digests(local_sweep)
    assert len(reference) >= 2 * len(CASES)  # an MCAP file and metadata.yaml per bag
    assert bag_digests(out) == reference
    assert index_without_run_facts(out) == index_without_run_facts(local_sweep)
    assert not (out / STAGING_DIR).exists() and not any(scratch.iterdir())
    # resumable in the same way: a second run on the other engine does nothing
    again = run_sweep(out, CASES, DURATION, start_ns=START_NS, workers=2, progress=False)
    assert again.ran == 0 and again.skipped == len(CASES)


def _file_state(out: Path, case_id: str) -> dict[str, tuple[int, int, str]]:
    return {
        p.name: (p.stat().st_ino, p.stat().st_mtime_ns, hashlib.sha256(p.read_bytes()).hexdigest())
        for p in (out / case_id).iterdir()
    }


def _half_written(out: Path) -> set[str]:
    """Case directories in the output that are not a closed bag (a file still staged)."""
    found = set()
    for case in CASES:
        bag = out / case.id
        if bag.is_dir() and (any(bag.glob(".part_*")) or not (bag / "metadata.yaml").is_file()):
            found.add(case.id)
    return found


def test_worker_killed_mid_case_is_retried_and_finished_bags_untouched(local_sweep, tmp_path):
    from distributed import Client, LocalCluster

    out = tmp_path / "ds"
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address="127.0.0.1:0",
    ) as cluster, Client(cluster) as client:  # fmt: skip
        worker_pids = set(client.run(os.getpid).values())
        assert len(worker_pids) == 2
        results: dict = {}
        runner = threading.Thread(
            target=lambda: results.update(result=run_sweep(
                out, CASES, DURATION, start_ns=START_NS, progress=False,
                engine=DaskEngine(cluster.scheduler_address),
            )),  # fmt: skip
        )
        runner.start()
        victim = None
        finished_before: dict[str, dict] = {}
        deadline = time.monotonic() + 120
        # wait for one bag in the output and another one being written by a worker
        half_written = set()  # case directories in the output that were not a closed bag
        while victim is None and runner.is_alive() and time.monotonic() < deadline:
            done = [c.id for c in CASES if (out / c.id / "metadata.yaml").is_file()]
            half_written.update(_half_written(out))
            staging = out / STAGING_DIR
            attempts = list(staging.iterdir()) if done and staging.is_dir() else []
            for attempt in attempts:
                if any(attempt.rglob("*.mcap")):
                    case_id, _host, pid, _ = attempt.name.rsplit(".", 3)
                    if not (out / case_id).exists():
                        finished_before = {c: _file_state(out, c) for c in done}
                        os.kill(int(pid), signal.SIGKILL)
                        victim = (case_id, int(pid))
                        break
            time.sleep(0.001)
        while runner.is_alive() and time.monotonic() < deadline:
            half_written.update(_half_written(out))
            time.sleep(0.002)
        runner.join(timeout=180)
    assert victim is not None, "no case was caught mid-bag (the sweep finished first)"
    case_id, pid = victim
    assert pid in worker_pids  # a real worker process of the cluster was killed
    assert not half_written  # a bag appeared in the output only whole
    result = results["result"]
    assert not result.failed and result.ran == len(CASES), result.failed
    entry = next(e for e in result.entries if e["case_id"] == case_id)
    assert entry["status"] == "complete"
    assert entry["worker"].rsplit(":", 1)[1] != str(pid)  # finished by another process
    # the bags published before the kill: same files (inode, mtime, bytes)
    assert finished_before
    for done_id, state in finished_before.items():
        assert _file_state(out, done_id) == state
    # every bag, the retried one included, is the reference bag
    assert bag_digests(out) == bag_digests(local_sweep)
    assert not (out / STAGING_DIR).exists()


def test_cm_benchmark_preset_cases():
    from gearbox_sim_ros.cli import build_parser
    from gearbox_sim_ros.commands.sweep import cases_from_args
    from gearbox_sim_ros.model.config import GearboxConfig
    from gearbox_sim_ros.recording.sweep import case_config
    from gearbox_sim_ros.stream import fault_label_text

    args = build_parser().parse_args(
        ["sweep", "--preset", "cm-benchmark", "--duration", "10", "--out", "unused"]
    )
    cases = cases_from_args(args)
    assert len(cases) == 7 * 3 * 3 * 3 == 189 and len({c.id for c in cases}) == 189
    configs = [case_config(GearboxConfig(), c) for c in cases]
    kinds: dict[str, set] = {}
    for config in configs:
        label = fault_label_text(config)
        kinds.setdefault(label.split()[0], set()).add(label)
        assert config.signal.noise_std > 0  # so that the seeds differ
    assert {k: len(v) for k, v in kinds.items()} == {"healthy": 1, "spall": 3, "crack": 3}
    assert {c.operating.speed_rpm for c in configs} == {1000.0, 1500.0, 2000.0}
    assert {c.operating.load_torque for c in configs} == {10.0, 20.0, 40.0}
    assert {c.signal.seed for c in configs} == {0, 1, 2}
    # --seeds overrides the preset's seeds
    args.seeds = [5, 6]
    assert {c.seed for c in cases_from_args(args)} == {5, 6}


def test_dask_sweep_cli_stops_cleanly_on_sigint_and_resumes(tmp_path):
    """As with the local pool: Ctrl-C closes the running cases' bags (interrupted),
    cases not started stay pending, and the next run (local pool) completes the rest."""
    import subprocess
    import sys

    from gearbox_sim_ros.recording.reading import read_messages

    out = tmp_path / "ds"
    argv = [sys.executable, "-m", "gearbox_sim_ros.cli", "sweep", "--out", str(out),
            "--spall-width-mm", "0,20,40", "--workers", "2", "--no-progress"]  # fmt: skip
    proc = subprocess.Popen(
        [*argv, "--engine", "dask", "--duration", "600"], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not any(out.rglob("*.mcap")):
        time.sleep(0.2)
    time.sleep(1.0)
    # Ctrl-C in a terminal: SIGINT to the whole process group, the Dask workers included
    os.killpg(proc.pid, signal.SIGINT)
    stdout, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "(dask)" in stdout
    index = json.loads((out / "index.json").read_text())["cases"]
    statuses = [e["status"] for e in index]
    assert "interrupted" in statuses and "complete" not in statuses
    for e in index:
        if e["status"] == "interrupted":  # closed properly: readable without recovery
            chunks = [m for m in read_messages(out / e["path"]) if m.topic == "/gearbox/accel"]
            assert len(chunks) * 0.1 == pytest.approx(e["duration_s"]) and chunks
        else:
            assert e["status"] == "pending" and not (out / e["path"]).exists()
    assert not (out / STAGING_DIR).exists()
    again = subprocess.run(
        [*argv, "--duration", "0.2"], capture_output=True, text=True, timeout=180
    )
    assert again.returncode == 0, again.stderr
    index = json.loads((out / "index.json").read_text())["cases"]
    assert [e["status"] for e in index] == ["complete"] * 3
