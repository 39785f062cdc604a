"""gearbox_sim_ros.dataset and `gearbox-sim export`, checked against the bags
read independently with rosbags (its own MCAP reader, types registered here
from the .msg files, nothing of this package's reading code)."""

from __future__ import annotations

import functools
import gc
import json
import subprocess
import sys
import tracemalloc
from pathlib import Path

import dask.array as da
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from gearbox_sim_ros.dataset import FAULT_TYPES, open_bag, open_sweep
from gearbox_sim_ros.recording.sweep import Case, run_sweep

REPO = Path(__file__).resolve().parents[1]
FS = 51200.0
DURATION = 0.5
SCENARIO = [
    {"at": 0.2, "set": {"spall_length_mm": 2.0, "spall_width_mm": 20.0, "spall_depth_mm": 1.0}},
    {"at": 0.4, "set": {"crack_angle_deg": 45.0, "speed_rpm": 1200.0}},
]
CASES = [
    Case("healthy", {}),
    Case("spall_w10", {"spall_width_mm": 10.0}),
    Case("crack_seed4", {"crack_angle_deg": 60.0, "noise_std": 0.05}, seed=4),
    Case("healthy_1800rpm", {"speed_rpm": 1800.0}),
    Case("spall_w40", {"spall_width_mm": 40.0}),
    Case("growing", {}, scenario=SCENARIO),
]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dataset") / "sweep"
    # split files every 0.2 s, so reads cross MCAP files
    result = run_sweep(out, CASES, DURATION, workers=2, progress=False, split_duration=0.2)
    assert not result.failed, result.failed
    return out


def _typestore():
    store = get_typestore(Stores.ROS2_KILTED)
    types = {}
    for path in sorted((REPO / "msg_defs/gearbox_sim_msgs/msg").glob("*.msg")):
        types.update(get_types_from_msg(path.read_text(), f"gearbox_sim_msgs/msg/{path.stem}"))
    store.register(types)
    return store


@functools.cache
def read_with_rosbags(bag: Path) -> dict:
    """Samples and labels of a bag, assembled here from rosbags' messages (read once)."""
    chunks: dict[str, list] = {"/gearbox/accel": [], "/gearbox/mesh": [], "/gearbox/tacho": []}
    states = {}
    with AnyReader([bag], default_typestore=_typestore()) as reader:
        for conn, _, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/gearbox/fault_state":
                states[msg.id] = msg
            elif conn.topic in chunks:
                chunks[conn.topic].append(msg)
    out = {}
    for topic, msgs in chunks.items():
        msgs.sort(key=lambda m: m.first_sample_index)
        n = len(msgs[0].channel_names)
        out[topic] = np.concatenate(
            [m.data.reshape(n, m.samples_per_channel) for m in msgs], axis=1
        )
    accel = chunks["/gearbox/accel"]
    out["sample_index"] = np.concatenate(
        [np.arange(m.first_sample_index, m.first_sample_index + m.samples_per_channel)
         for m in accel]
    )  # fmt: skip
    out["fault_id"] = np.concatenate([[m.fault_id] * m.samples_per_channel for m in accel])
    out["states"] = states
    return out


@pytest.mark.parametrize("case_id", ["crack_seed4", "growing"])
def test_open_bag_matches_rosbags_sample_for_sample(sweep, case_id):
    bag = sweep / case_id
    ds = open_bag(bag, block_seconds=0.15)  # blocks that do not align with the files
    ref = read_with_rosbags(bag)
    n = round(DURATION * FS)
    assert ds.sizes == {"channel": 4, "time": n, "fault_state": len(ref["states"])}
    assert isinstance(ds.accel.data, da.Array) and ds.accel.data.numblocks[1] > 1
    np.testing.assert_array_equal(ds.accel.values, ref["/gearbox/accel"])
    np.testing.assert_array_equal(ds.mesh_force.values, ref["/gearbox/mesh"][0])
    np.testing.assert_array_equal(ds.transmission_error.values, ref["/gearbox/mesh"][2])
    np.testing.assert_array_equal(ds.pinion_angle.values, ref["/gearbox/tacho"][0])
    np.testing.assert_array_equal(ds.tacho.values, ref["/gearbox/tacho"][1])
    np.testing.assert_array_equal(ds.sample_index.values, ref["sample_index"])
    np.testing.assert_array_equal(ds.time.values, ref["sample_index"] / FS)
    np.testing.assert_array_equal(ds.fault_id.values, ref["fault_id"])
    # per-sample labels: each sample's fault state, looked up independently
    state_of = [ref["states"][f] for f in ref["fault_id"]]
    np.testing.assert_array_equal(ds.spall_width.values, [s.spall_width for s in state_of])
    np.testing.assert_array_equal(ds.crack_angle.values, [s.crack_angle for s in state_of])
    np.testing.assert_array_equal(ds.pinion_speed.values, [s.pinion_speed for s in state_of])
    expected_type = [
        FAULT_TYPES.index(
            {(False, False): "healthy", (True, False): "spall", (False, True): "crack",
             (True, True): "spall+crack"}[(s.spall_width > 0, s.crack_angle > 0)]
        )
        for s in state_of
    ]  # fmt: skip
    np.testing.assert_array_equal(ds.fault_type.values, expected_type)
    assert list(ds.channel.values) == ["sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y"]
    assert ds.attrs["case_id"] == case_id
    assert ds.attrs["seed"] == (4 if case_id == "crack_seed4" else 0)
    assert "gears:" in ds.attrs["config_yaml"]


def test_growing_scenario_labels_change_at_the_chunk_boundaries(sweep):
    ds = open_bag(sweep / "growing")
    types = ds.fault_type.values
    # 0.2 s and 0.4 s are chunk boundaries (0.1 s chunks)
    assert set(types[: round(0.2 * FS)]) == {FAULT_TYPES.index("healthy")}
    assert set(types[round(0.2 * FS) : round(0.4 * FS)]) == {FAULT_TYPES.index("spall")}
    assert set(types[round(0.4 * FS) :]) == {FAULT_TYPES.index("spall+crack")}
    assert list(ds.fault_state_effective_sample_index.values) == [0, 10240, 20480]


def test_open_sweep_has_case_dimension_and_matches_each_bag(sweep):
    ds = open_sweep(sweep)
    assert list(ds.case.values) == [c.id for c in CASES]
    assert ds.accel.dims == ("case", "channel", "time")
    assert ds.fault_type.dims == ("case", "time")
    for case in ("spall_w10", "growing"):
        ref = read_with_rosbags(sweep / case)
        np.testing.assert_array_equal(ds.accel.sel(case=case).values, ref["/gearbox/accel"])
        np.testing.assert_array_equal(ds.fault_id.sel(case=case).values, ref["fault_id"])
    assert int(ds.seed.sel(case="crack_seed4")) == 4
    assert float(ds.param_speed_rpm.sel(case="healthy_1800rpm")) == 1800.0
    assert np.isnan(float(ds.param_speed_rpm.sel(case="healthy")))
    # fault states padded per case (growing has 3, the others 1)
    assert list(ds.fault_state_id.sel(case="healthy").values) == [0, -1, -1]


def test_open_sweep_is_lazy(sweep):
    open_sweep(sweep)  # imports and caches warm
    gc.collect()
    tracemalloc.start()
    try:
        ds = open_sweep(sweep)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    signal_bytes = sum(ds[v].nbytes for v in ("accel", "mesh_force", "mesh_stiffness",
                                              "transmission_error", "tacho"))  # fmt: skip
    # opening indexes the chunks and builds the task graph; it never holds the samples
    # (here ~1 MB of index, shared time coordinate and graph against 5 MB of signals;
    # the graph grows per 1 s block, the signals per sample)
    assert all(isinstance(ds[v].data, da.Array) for v in ("accel", "tacho", "fault_type"))
    assert peak < 0.5 * signal_bytes, (peak, signal_bytes)


# ---------------------------------------------------------------- export

PARQUET_READER = r"""
import json, sys
import pyarrow.parquet as pq
table = pq.read_table(sys.argv[1])
rows = table.select([c for c in table.column_names if c != "sensor2_y"]).to_pylist()
assert "gearbox_sim_ros" not in sys.modules
print(json.dumps(rows))
"""

NETCDF_READER = r"""
import glob, json, os, sys
import xarray as xr
out = []
for path in sorted(glob.glob(os.path.join(sys.argv[1], "windows", "*.nc"))):
    with xr.open_dataset(path) as w:
        for k in range(w.sizes["window"]):
            row = {v: w[v].values[k] for v in w.data_vars if v != "signal"}
            row = {v: x.item() if hasattr(x, "item") else x for v, x in row.items()}
            if "signal" in w:
                row["sensor1_x"] = w.signal.values[k, 0].tolist()
            else:
                with xr.open_dataset(os.path.join(sys.argv[1], row["signal_file"])) as s:
                    a = row["signal_start"]
                    row["sensor1_x"] = s.signal.values[0, a : a + row["n_samples"]].tolist()
            out.append(row)
assert "gearbox_sim_ros" not in sys.modules
print(json.dumps(out))
"""


def _read_alone(script: str, path: Path) -> list[dict]:
    """Rows read in a process that has only pyarrow / xarray (never this package)."""
    result = subprocess.run(
        [sys.executable, "-I", "-c", script, str(path)], capture_output=True, text=True,
        timeout=120, cwd=path,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def _export(*args: str) -> subprocess.CompletedProcess:
    result = subprocess.run(
        [sys.executable, "-m", "gearbox_sim_ros.cli", "export", *args],
        capture_output=True, text=True, timeout=180,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    return result


def _expected_windows(sweep: Path, window: int, hop: int) -> tuple[dict, dict, int]:
    """Kept windows {(case, start): (fault_type, state)} and rosbags data, per case."""
    kept, refs, dropped = {}, {}, 0
    type_names = {(False, False): "healthy", (True, False): "spall", (False, True): "crack",
                  (True, True): "spall+crack"}  # fmt: skip
    for case in CASES:
        ref = refs[case.id] = read_with_rosbags(sweep / case.id)
        fid = ref["fault_id"]
        for start in range(0, len(fid) - window + 1, hop):
            ids = set(fid[start : start + window])
            if len(ids) > 1:
                dropped += 1
                continue
            state = ref["states"][ids.pop()]
            key = (state.spall_width > 0, state.crack_angle > 0)
            kept[(case.id, start)] = (type_names[key], state)
    return kept, refs, dropped


def _check_rows(rows: list[dict], sweep: Path, window: int, hop: int) -> None:
    kept, refs, _ = _expected_windows(sweep, window, hop)
    assert {(r["case_id"], r["start_sample"]) for r in rows} == set(kept)
    assert len(rows) == len(kept)
    for r in rows:
        fault_type, state = kept[(r["case_id"], r["start_sample"])]
        assert r["fault_type"] == fault_type
        assert r["spall_width"] == state.spall_width and r["crack_angle"] == state.crack_angle
        assert r["pinion_speed"] == state.pinion_speed
        assert r["load_torque"] == state.load_torque
        assert r["n_samples"] == window
        expected = refs[r["case_id"]]["/gearbox/accel"][0, r["start_sample"] :][:window]
        np.testing.assert_array_equal(np.asarray(r["sensor1_x"], dtype=np.float32), expected)
    # splits per run: every case's windows in exactly one split
    splits_of: dict[str, set] = {}
    for r in rows:
        splits_of.setdefault(r["case_id"], set()).add(r["split"])
    assert all(len(s) == 1 for s in splits_of.values()), splits_of


def test_export_parquet_windows_labels_splits_and_data_card(sweep, tmp_path):
    out = tmp_path / "parquet"
    window, hop = round(0.05 * FS), round(0.03 * FS)
    _export(str(sweep), "--format", "parquet", "--window", "0.05", "--hop", "0.03",
            "--out", str(out), "--split", "0.5,0.25,0.25", "--split-seed", "3")  # fmt: skip
    rows = _read_alone(PARQUET_READER, out / "windows")
    _check_rows(rows, sweep, window, hop)
    card = json.loads((out / "datacard.json").read_text())
    _, _, dropped = _expected_windows(sweep, window, hop)
    assert dropped > 0 and card["window"]["dropped_transition"] == dropped
    # the card's counts are the rows' counts
    per_class_split: dict = {}
    for r in rows:
        key = (r["fault_type"], r["split"])
        per_class_split[key] = per_class_split.get(key, 0) + 1
    card_counts = {(c, s): n for c, row in card["counts"]["per_class_and_split"].items()
                   for s, n in row.items() if n}  # fmt: skip
    assert card_counts == per_class_split
    assert card["counts"]["windows"] == len(rows)
    # the card's split lists: disjoint, covering every case, as in the rows and splits.csv
    lists = card["splits"]["runs"]
    all_listed = [c for ids in lists.values() for c in ids]
    assert sorted(all_listed) == sorted(c.id for c in CASES)
    assert len(set(all_listed)) == len(all_listed)
    for r in rows:
        assert r["case_id"] in lists[r["split"]]
    csv_rows = (out / "splits.csv").read_text().splitlines()[1:]
    assert {line.split(",")[0]: line.split(",")[1] for line in csv_rows} == {
        c: s for s, ids in lists.items() for c in ids
    }
    assert card["splits"]["seed"] == 3 and card["seeds"]["run_seeds"] == [0, 4]
    assert set(card["label_schema"]) <= set(rows[0]) | {"sensor2_y"}
    assert "spall_width (m)" in card["varied"] and card["varied"]["seed"] == [0, 4]
    assert card["gearbox_config"]["gears"]["pinion"]["teeth"] == 25
    assert {"numpy", "xarray", "pyarrow", "python"} <= set(card["versions"])
    md = (out / "datacard.md").read_text()
    assert "dropped" in md and "| healthy |" in md and "teeth: 25" in md


def test_export_netcdf_inline_and_pointer_readable_with_xarray_alone(sweep, tmp_path):
    from gearbox_sim_ros.dataset.export import export

    window = round(0.1 * FS)
    for samples in ("inline", "pointer"):
        out = tmp_path / samples
        # in-process (the command line is exercised by the Parquet test)
        export(sweep, out, fmt="netcdf", window_s=0.1, hop_s=0.1, samples=samples)
        rows = _read_alone(NETCDF_READER, out)
        _check_rows(rows, sweep, window, window)
        assert (samples == "pointer") == (out / "signals").is_dir()


def test_export_splits_per_run_stratified_and_seeded(sweep):
    from gearbox_sim_ros.dataset.export import SPLITS, assign_splits, find_runs

    _, runs = find_runs(sweep)
    seen = set()
    for seed in range(20):
        assign_splits(runs, (0.4, 0.3, 0.3), seed)
        by_split = {s: {r.case_id for r in runs if r.split == s} for s in SPLITS}
        assert set.union(*by_split.values()) == {c.id for c in CASES}
        assert sum(len(v) for v in by_split.values()) == len(CASES)  # no case in two splits
        # classes: healthy 2, spall 2, crack 1, scenario 1; per class, largest remainder of
        # 0.4/0.3/0.3: a class of two gives train 1 + validation 1, a class of one train 1
        assert [len(by_split[s]) for s in SPLITS] == [4, 2, 0]
        seen.add(frozenset(by_split["train"]))
    assert len(seen) > 1  # the seed draws which runs


def test_export_rejects_bad_windows_with_one_line(sweep, tmp_path):
    result = subprocess.run(
        [sys.executable, "-m", "gearbox_sim_ros.cli", "export", str(sweep), "--format",
         "parquet", "--window", "5", "--hop", "0.1", "--out", str(tmp_path / "x")],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0
    assert "--window = 5.0 s is out of range" in result.stderr
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("fmt", ["parquet", "netcdf"])
def test_export_in_small_batches_gives_the_same_windows(sweep, tmp_path, monkeypatch, fmt):
    """Samples are read and written a batch of windows at a time (memory ~ one batch):
    with batches far smaller than a run, every window is still the bag's samples."""
    import pyarrow.parquet as pq
    import xarray as xr

    from gearbox_sim_ros.dataset import export as export_module

    monkeypatch.setattr(export_module, "BATCH_SAMPLES", 3000)  # ~9 batches per run
    out = tmp_path / fmt
    export_module.export(sweep, out, fmt=fmt, window_s=0.02, hop_s=0.015)
    window, hop = round(0.02 * FS), round(0.015 * FS)
    if fmt == "parquet":
        rows = pq.read_table(out / "windows").to_pylist()
    else:
        rows = []
        for path in sorted((out / "windows").glob("*.nc")):
            with xr.open_dataset(path) as w:
                for k in range(w.sizes["window"]):
                    row = {v: w[v].values[k] for v in w.data_vars if v != "signal"}
                    row["sensor1_x"] = w.signal.values[k, 0]
                    rows.append(row)
    _check_rows(rows, sweep, window, hop)
