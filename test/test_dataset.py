"""gearbox_sim_ros.dataset and `gearbox-sim export`, checked against the bags
read independently with rosbags (its own MCAP reader, types registered here
from the .msg files, nothing of this package's reading code)."""

from __future__ import annotations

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


def read_with_rosbags(bag: Path) -> dict:
    """Samples and labels of a bag, assembled here from rosbags' messages."""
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
