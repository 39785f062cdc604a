"""Windows with one label each, splits per run, and a data card (``gearbox-sim export``).

Layout of an export directory ``OUT`` (written as ``OUT.partial-<pid>`` and
renamed when complete, so ``OUT`` is whole or absent):

* ``windows/<case id>.parquet`` or ``.nc``: one row (Parquet) or one index
  along ``window`` (NetCDF) per window: case id, seed, split, window index,
  first sample, label (fault type and sizes in SI), operating point, and the
  samples of each channel (``inline``) or a pointer to them (``pointer``:
  ``signal_file`` and ``signal_start`` into ``signals/<case id>.*``, which
  hold every sample of the case once).
* ``splits.csv``: the split of every case; ``datacard.md`` and ``datacard.json``.

A window that straddles a fault change is dropped (it has no single label);
so is one that straddles a gap in the samples. Both are counted in the data
card. Splits are drawn per case (per run), never per window, stratified by
the case's class, so the windows of one run are all in one split.
"""

from __future__ import annotations

import csv
import dataclasses
import json
import os
import platform
import shutil
from collections import Counter
from collections.abc import Sequence
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .. import __version__
from ..model.config import ConfigError
from ..stream import TOPIC_ACCEL, TOPIC_MESH, TOPIC_TACHO
from ._bag import (
    FAULT_FIELDS,
    FAULT_TYPES,
    OPERATING_FIELDS,
    BagIndex,
    fault_type_code,
    fault_type_name,
    index_bag,
    read_block,
)
from ._sweep import sweep_entries

FORMATS = ("parquet", "netcdf")
SPLITS = ("train", "validation", "test")
DEFAULT_CHANNELS = ("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y")
INLINE_MAX_SAMPLES = 65536  # per channel; longer windows are written as pointers in "auto"
BATCH_SAMPLES = 512_000  # samples per channel read at once (10 s at 51.2 kHz)
TRANSITION_POLICY = "dropped"

#: the label and bookkeeping columns of every window, with unit and meaning
LABEL_SCHEMA: dict[str, tuple[str, str, str]] = {
    "case_id": ("string", "", "the run (sweep case or bag) the window is from"),
    "seed": ("int64", "", "noise seed of the run"),
    "split": ("string", "", "train, validation or test (drawn per run)"),
    "window_index": ("int64", "", "index of the window in its run (0 = first kept or dropped)"),
    "start_sample": ("int64", "", "sample index (since the run's sample 0) of the first sample"),
    "start_time": ("float64", "s", "time of the first sample since the run's sample 0"),
    "n_samples": ("int64", "", "samples per channel in the window"),
    "sample_rate": ("float64", "Hz", "sampling rate"),
    "fault_id": ("int64", "", "id of the run's fault state in effect (FaultState.id)"),
    "fault_type": ("string", "", "healthy, spall, crack, bearing, or several joined by +"),
    "fault_label": ("string", "", "the fault state's label text"),
    "spall_length": ("float64", "m", "spall length along the involute (0 = none)"),
    "spall_width": ("float64", "m", "spall width across the face (0 = none)"),
    "spall_depth": ("float64", "m", "spall depth (0 = none)"),
    "spall_position": ("float64", "m", "the paper's L (fault.spall.position_reference)"),
    "spall_tooth": ("int64", "", "spalled tooth (of the member fault.spall.gear names)"),
    "crack_angle": ("float64", "rad", "shaft-1 crack angle (0 = none)"),
    "crack_initial_angle": ("float64", "rad", "phase of the crack's breathing function"),
    "bearing_defect": ("string", "", "local bearing defect: none, outer, inner or ball"),
    "bearing_defect_bearing": ("int64", "", "the defective bearing (shaft number)"),
    "bearing_defect_width": ("float64", "m", "bearing defect width (0 = none)"),
    "bearing_defect_depth": ("float64", "m", "bearing defect depth (0 = none)"),
    "bearing_defect_angle": ("float64", "rad", "bearing defect angle from the load zone's centre"),
    "bearing_defect_slip": ("float64", "1", "cage slip (standard deviation, fraction)"),
    "pinion_speed": ("float64", "rad/s", "operating point: pinion speed"),
    "load_torque": ("float64", "N m", "operating point: load torque"),
    "noise_std": ("float64", "m/s^2", "std of the accelerometer noise"),
}
POINTER_SCHEMA = {
    "signal_file": ("string", "", "file holding the run's samples, relative to the export"),
    "signal_start": ("int64", "", "position of the first sample in that file's time axis"),
}


@dataclasses.dataclass
class Run:
    """One run to export: a case of a sweep, or a lone bag."""

    case_id: str
    path: Path
    index: BagIndex
    seed: int
    parameters: dict[str, float]
    split: str = ""

    @property
    def case_class(self) -> str:
        """What the split is stratified by: the fault type(s) the run goes through."""
        ids = sorted(self.index.fault_states)
        types = [fault_type_name(fault_type_code(self.index.fault_states[i])) for i in ids]
        return " -> ".join(dict.fromkeys(types))


def _dist_version(name: str) -> str:
    try:
        return version(name)
    except PackageNotFoundError:
        return "not installed"


def parse_ratios(text: str) -> tuple[float, float, float]:
    """``0.7,0.15,0.15`` -> ratios of train, validation, test (each >= 0, sum 1)."""
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or any(not (0 <= v <= 1) for v in values) or abs(sum(values) - 1) > 1e-9:
        raise ConfigError(
            f"--split = {text!r} is out of range: allowed three ratios train,validation,test, "
            "each 0 <= value <= 1, summing to 1 (e.g. 0.7,0.15,0.15)"
        )
    return values  # type: ignore[return-value]


def assign_splits(runs: list[Run], ratios: Sequence[float], seed: int) -> None:
    """Give every run a split: per class, shuffled with ``seed``, counts by largest remainder."""
    rng = np.random.default_rng(seed)
    by_class: dict[str, list[Run]] = {}
    for run in sorted(runs, key=lambda r: r.case_id):
        by_class.setdefault(run.case_class, []).append(run)
    for cls in sorted(by_class):
        group = by_class[cls]
        order = rng.permutation(len(group))
        exact = np.asarray(ratios) * len(group)
        counts = np.floor(exact).astype(int)
        for k in np.argsort(-(exact - counts), kind="stable")[: len(group) - counts.sum()]:
            counts[k] += 1
        bounds = np.cumsum(counts)
        for position, run_number in enumerate(order):
            group[run_number].split = SPLITS[int(np.searchsorted(bounds, position, side="right"))]


def find_runs(source: Path) -> tuple[str, list[Run]]:
    """("sweep" or "bag", the runs) of an export source."""
    if (source / "index.json").is_file():
        runs = []
        for entry in sweep_entries(source):
            index = index_bag(source / entry["path"])
            seed = int(index.metadata.get("gearbox_sim.seed", entry.get("seed") or 0))
            runs.append(Run(entry["case_id"], source / entry["path"], index, seed,
                            dict(entry.get("parameters") or {})))  # fmt: skip
        return "sweep", runs
    if (source / "metadata.yaml").is_file():
        index = index_bag(source)
        case_id = index.metadata.get("gearbox_sim.case_id", source.name)
        seed = int(index.metadata.get("gearbox_sim.seed", 0))
        values = json.loads(index.metadata.get("gearbox_sim.case_values", "{}"))
        return "bag", [Run(case_id, source, index, seed, values)]
    raise ConfigError(
        f"SWEEP_OR_BAG = {str(source)!r} is neither a sweep (index.json) nor a bag (metadata.yaml)"
    )


def _channel_sources(index: BagIndex, channels: Sequence[str]) -> list[tuple[str, int]]:
    """(topic, row) of every requested channel."""
    sources = []
    for name in channels:
        for topic in (TOPIC_ACCEL, TOPIC_MESH, TOPIC_TACHO):
            names = index.topics[topic].channels
            if name in names:
                sources.append((topic, names.index(name)))
                break
        else:
            allowed = [c for t in (TOPIC_ACCEL, TOPIC_MESH, TOPIC_TACHO)
                       for c in index.topics[t].channels]  # fmt: skip
            raise ConfigError(f"--channels: unknown channel {name!r}: allowed {', '.join(allowed)}")
    return sources


def read_samples(index: BagIndex, channels: Sequence[str], start: int, stop: int) -> np.ndarray:
    """Samples [start, stop) (positions in the run's sample order) of the channels (float32)."""
    counts = index.counts
    edges = np.concatenate([[0], np.cumsum(counts)])
    i0 = int(np.searchsorted(edges, start, side="right")) - 1
    i1 = int(np.searchsorted(edges, stop, side="left"))
    out = np.empty((len(channels), stop - start), dtype=np.float32)
    files = [str(f) for f in index.files]
    by_topic: dict[str, list[tuple[int, int]]] = {}
    for k, (topic, row) in enumerate(_channel_sources(index, channels)):
        by_topic.setdefault(topic, []).append((k, row))
    for topic_name, rows in by_topic.items():
        topic = index.topics[topic_name]
        block = read_block(
            [files[f] for f in sorted(set(topic.files[i0:i1]))], topic.topic, topic.type_name,
            topic.log_times[i0], topic.log_times[i1 - 1], topic.first_samples[i0:i1],
            topic.counts[i0:i1], len(topic.channels),
        )  # fmt: skip
        offset = start - int(edges[i0])
        for k, row in rows:
            out[k] = block[row, offset : offset + stop - start]
    return out


@dataclasses.dataclass
class RunWindows:
    starts: np.ndarray  # positions of the kept windows
    window_index: np.ndarray
    fault_ids: np.ndarray
    dropped_transition: int
    dropped_gap: int


def plan_windows(index: BagIndex, window: int, hop: int) -> RunWindows:
    """The windows of a run: every hop, dropping those across a fault change or a gap."""
    n = index.n_samples
    starts = np.arange(0, max(n - window + 1, 0), hop, dtype=np.int64)
    counts = index.counts
    edges = np.concatenate([[0], np.cumsum(counts)])
    fault = np.asarray(index.topics[TOPIC_ACCEL].fault_ids, dtype=np.int64)
    first = index.first_samples
    chunk_of_start = np.searchsorted(edges, starts, side="right") - 1
    chunk_of_end = np.searchsorted(edges, starts + window - 1, side="right") - 1
    # fault changes and gaps happen only at chunk boundaries: compare chunk ranges
    change = np.concatenate([[0], np.cumsum(fault[1:] != fault[:-1])])
    gap = np.concatenate([[0], np.cumsum(first[1:] != first[:-1] + counts[:-1])])
    straddles_fault = change[chunk_of_end] != change[chunk_of_start]
    straddles_gap = (gap[chunk_of_end] != gap[chunk_of_start]) & ~straddles_fault
    keep = ~(straddles_fault | straddles_gap)
    return RunWindows(
        starts[keep], np.flatnonzero(keep), fault[chunk_of_start[keep]],
        int(straddles_fault.sum()), int(straddles_gap.sum()),
    )  # fmt: skip


def _label_columns(run: Run, plan: RunWindows, window: int) -> dict[str, np.ndarray]:
    index = run.index
    sample_index = index.first_samples
    edges = np.concatenate([[0], np.cumsum(index.counts)])
    chunk = np.searchsorted(edges, plan.starts, side="right") - 1
    start_sample = sample_index[chunk] + (plan.starts - edges[chunk])
    states = [index.fault_states[int(f)] for f in plan.fault_ids]
    n = len(plan.starts)
    cols: dict[str, np.ndarray] = {
        "case_id": np.array([run.case_id] * n, dtype=object),
        "seed": np.full(n, run.seed, dtype=np.int64),
        "split": np.array([run.split] * n, dtype=object),
        "window_index": plan.window_index.astype(np.int64),
        "start_sample": start_sample.astype(np.int64),
        "start_time": start_sample / index.sample_rate,
        "n_samples": np.full(n, window, dtype=np.int64),
        "sample_rate": np.full(n, index.sample_rate),
        "fault_id": plan.fault_ids.astype(np.int64),
        "fault_type": np.array([fault_type_name(fault_type_code(s)) for s in states], dtype=object),
        "fault_label": np.array([s["label"] for s in states], dtype=object),
    }
    for name in FAULT_FIELDS:
        dtype = np.int64 if name in ("spall_tooth", "bearing_defect_bearing") else np.float64
        cols[name] = np.array([s[name] for s in states], dtype=dtype)
    cols["bearing_defect"] = np.array([s.get("bearing_defect", "none") for s in states],
                                      dtype=object)  # fmt: skip
    rows = index.operating_rows(start_sample)
    if rows is not None:  # the operating point of each window's first sample
        for name in OPERATING_FIELDS:
            cols[name] = np.array([index.operating_points[r][name] for r in rows], dtype=float)
    return cols


def _write_signals(run: Run, channels: Sequence[str], fmt: str, path: Path) -> None:
    """Every sample of a run once (pointer mode), in batches."""
    n = run.index.n_samples
    sample_index = run.index.sample_index()
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        schema = pa.schema([("sample_index", pa.int64())] + [(c, pa.float32()) for c in channels])
        with pq.ParquetWriter(path, schema) as writer:
            for a in range(0, n, BATCH_SAMPLES):
                b = min(n, a + BATCH_SAMPLES)
                data = read_samples(run.index, channels, a, b)
                arrays = [pa.array(sample_index[a:b])] + [pa.array(row) for row in data]
                writer.write_table(pa.Table.from_arrays(arrays, schema=schema))
        return
    import h5netcdf
    import h5py

    with h5netcdf.File(path, "w") as f:
        f.dimensions = {"channel": len(channels), "time": n}
        var = f.create_variable("channel", ("channel",), dtype=h5py.string_dtype())
        var[:] = np.array(list(channels), dtype=object)
        f.create_variable("sample_index", ("time",), data=sample_index)
        t = f.create_variable("time", ("time",), data=sample_index / run.index.sample_rate)
        t.attrs["units"] = "s"
        sig = f.create_variable("signal", ("channel", "time"), dtype="f4", chunks=True)
        for a in range(0, n, BATCH_SAMPLES):
            b = min(n, a + BATCH_SAMPLES)
            sig[:, a:b] = read_samples(run.index, channels, a, b)


def _batches(plan: RunWindows, window: int) -> list[tuple[int, int]]:
    """Ranges [k, last) of windows whose samples span about BATCH_SAMPLES (at least one)."""
    batches, k = [], 0
    while k < len(plan.starts):
        a = int(plan.starts[k])
        last = int(np.searchsorted(plan.starts, a + max(BATCH_SAMPLES, window) - window, "right"))
        last = max(last, k + 1)
        batches.append((k, last))
        k = last
    return batches


def _window_samples(
    run: Run, plan: RunWindows, window: int, channels: Sequence[str], k: int, last: int
) -> np.ndarray:
    """(windows k..last-1, channels, samples) float32, read in one go."""
    a = int(plan.starts[k])
    data = read_samples(run.index, channels, a, int(plan.starts[last - 1]) + window)
    out = np.empty((last - k, len(channels), window), dtype=np.float32)
    for j in range(k, last):
        s = int(plan.starts[j]) - a
        out[j - k] = data[:, s : s + window]
    return out


_ARROW_TYPES = {"string": "string", "int64": "int64", "float64": "float64"}


def _write_windows(
    run: Run, plan: RunWindows, window: int, channels: Sequence[str], fmt: str, out: Path,
    pointer: str | None,
) -> None:  # fmt: skip
    """One file of a run's windows, written in batches (memory ~ one batch of samples)."""
    cols = _label_columns(run, plan, window)  # a few hundred bytes per window
    schema_cols = dict(LABEL_SCHEMA)
    if pointer is not None:
        cols["signal_file"] = np.array([pointer] * len(plan.starts), dtype=object)
        cols["signal_start"] = plan.starts.astype(np.int64)
        schema_cols.update(POINTER_SCHEMA)
    units = {k: v[1] for k, v in schema_cols.items() if v[1]}
    units.update({c: _channel_unit(run.index, c) for c in channels})
    batches = _batches(plan, window)
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        fields = [pa.field(k, getattr(pa, _ARROW_TYPES[v[0]])()) for k, v in schema_cols.items()]
        if pointer is None:
            fields += [pa.field(c, pa.list_(pa.float32(), window)) for c in channels]
        schema = pa.schema(fields, metadata={f"unit.{k}": v for k, v in units.items()})
        with pq.ParquetWriter(out / f"{run.case_id}.parquet", schema, compression="zstd") as w:
            for k, last in batches or [(0, 0)]:
                arrays = [pa.array(list(cols[f.name][k:last]) if cols[f.name].dtype == object
                                   else cols[f.name][k:last], type=f.type)
                          for f in fields[: len(schema_cols)]]  # fmt: skip
                if pointer is None and last > k:
                    samples = _window_samples(run, plan, window, channels, k, last)
                    for c in range(len(channels)):
                        flat = pa.array(samples[:, c, :].reshape(-1), type=pa.float32())
                        arrays.append(pa.FixedSizeListArray.from_arrays(flat, window))
                elif pointer is None:
                    arrays += [pa.array([], type=pa.list_(pa.float32(), window))] * len(channels)
                w.write_table(pa.Table.from_arrays(arrays, schema=schema))
        return
    import h5netcdf
    import h5py

    n = len(plan.starts)
    with h5netcdf.File(out / f"{run.case_id}.nc", "w") as f:
        f.dimensions = {"window": n, "channel": len(channels), "sample": window}
        f.attrs["case_id"] = run.case_id
        f.attrs["split"] = run.split
        var = f.create_variable("channel", ("channel",), dtype=h5py.string_dtype())
        var[:] = np.array(list(channels), dtype=object)
        for name, values in cols.items():
            if values.dtype == object:
                var = f.create_variable(name, ("window",), dtype=h5py.string_dtype())
                if n:
                    var[:] = values
            else:
                var = f.create_variable(name, ("window",), data=values)
            if name in units:
                var.attrs["units"] = units[name]
        if pointer is None:
            sig = f.create_variable(
                "signal", ("window", "channel", "sample"), dtype="f4",
                chunks=(1, len(channels), window) if n else None,
            )  # fmt: skip
            sig.attrs["channel_units"] = ",".join(units[c] for c in channels)
            for k, last in batches:
                sig[k:last] = _window_samples(run, plan, window, channels, k, last)


def _channel_unit(index: BagIndex, name: str) -> str:
    for topic in index.topics.values():
        if name in topic.channels:
            return topic.units[topic.channels.index(name)]
    return ""


def export(
    source: str | Path,
    out: str | Path,
    *,
    fmt: str,
    window_s: float,
    hop_s: float,
    ratios: Sequence[float] = (0.7, 0.15, 0.15),
    split_seed: int = 0,
    channels: Sequence[str] = DEFAULT_CHANNELS,
    samples: str = "auto",
    inline_max_samples: int = INLINE_MAX_SAMPLES,
) -> dict[str, Any]:
    """Export a sweep or a bag as windows (see the module notes); returns the data card."""
    if fmt not in FORMATS:
        raise ConfigError(f"--format = {fmt!r}: allowed {', '.join(FORMATS)}")
    if samples not in ("auto", "inline", "pointer"):
        raise ConfigError(f"--samples = {samples!r}: allowed auto, inline, pointer")
    source, out = Path(source), Path(out)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(f"--out = {str(out)!r} exists and is not an empty directory")
    kind, runs = find_runs(source)
    rates = {r.index.sample_rate for r in runs}
    if len(rates) != 1:
        raise ConfigError(f"{source}: runs with different sample rates {sorted(rates)}")
    fs = rates.pop()
    window = round(window_s * fs)
    hop = round(hop_s * fs)
    shortest = min(r.index.n_samples for r in runs)
    if not 1 <= window <= shortest:
        raise ConfigError(
            f"--window = {window_s!r} s is out of range: allowed {1 / fs:g} <= value <= "
            f"{shortest / fs:g} s (one sample to the shortest run)"
        )
    if hop < 1:
        raise ConfigError(f"--hop = {hop_s!r} s is out of range: allowed value >= {1 / fs:g} s")
    _channel_sources(runs[0].index, channels)
    pointer = samples == "pointer" or (samples == "auto" and window > inline_max_samples)
    assign_splits(runs, ratios, split_seed)
    ext = "parquet" if fmt == "parquet" else "nc"
    partial = out.parent / f"{out.name}.partial-{os.getpid()}"
    shutil.rmtree(partial, ignore_errors=True)
    (partial / "windows").mkdir(parents=True)
    if pointer:
        (partial / "signals").mkdir()
    counts: Counter = Counter()
    dropped_transition = dropped_gap = 0
    try:
        for run in runs:
            plan = plan_windows(run.index, window, hop)
            dropped_transition += plan.dropped_transition
            dropped_gap += plan.dropped_gap
            pointer_file = None
            if pointer:
                pointer_file = f"signals/{run.case_id}.{ext}"
                _write_signals(run, channels, fmt, partial / pointer_file)
            _write_windows(run, plan, window, channels, fmt, partial / "windows", pointer_file)
            for fid in plan.fault_ids:
                cls = fault_type_name(fault_type_code(run.index.fault_states[int(fid)]))
                counts[(cls, run.split)] += 1
        with (partial / "splits.csv").open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["case_id", "split", "class", "seed"])
            for run in runs:
                writer.writerow([run.case_id, run.split, run.case_class, run.seed])
        card = data_card(
            source, kind, runs, fmt=fmt, window=window, hop=hop, fs=fs, ratios=ratios,
            split_seed=split_seed, channels=channels, pointer=pointer, counts=counts,
            dropped_transition=dropped_transition, dropped_gap=dropped_gap,
        )  # fmt: skip
        (partial / "datacard.json").write_text(json.dumps(card, indent=1))
        (partial / "datacard.md").write_text(data_card_markdown(card))
        if out.exists():
            out.rmdir()
        os.rename(partial, out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    return card


def _varied(runs: list[Run]) -> dict[str, list[Any]]:
    """Sweep parameters and fault-state fields (SI) that take more than one value."""
    varied: dict[str, list[Any]] = {}
    params = sorted({k for r in runs for k in r.parameters})
    for name in params:
        values = sorted({r.parameters.get(name) for r in runs}, key=lambda v: (v is None, v))
        if len(values) > 1:
            varied[f"case parameter {name}"] = values
    for name, unit in FAULT_FIELDS.items():
        values = sorted({s[name] for r in runs for s in r.index.fault_states.values()})
        if len(values) > 1:
            varied[f"{name} ({unit})"] = values
    seeds = sorted({r.seed for r in runs})
    if len(seeds) > 1:
        varied["seed"] = seeds
    scenario_runs = sum(1 for r in runs if len(r.index.fault_states) > 1)
    if scenario_runs:
        varied["runs with a fault change (scenario)"] = [scenario_runs]
    return varied


def data_card(
    source: Path, kind: str, runs: list[Run], *, fmt: str, window: int, hop: int, fs: float,
    ratios: Sequence[float], split_seed: int, channels: Sequence[str], pointer: bool,
    counts: Counter, dropped_transition: int, dropped_gap: int,
) -> dict[str, Any]:  # fmt: skip
    """What the export holds, as a JSON-able dict."""
    per_class = Counter()
    per_split = Counter()
    for (cls, split), n in counts.items():
        per_class[cls] += n
        per_split[split] += n
    config_yaml = runs[0].index.metadata.get("gearbox_sim.config_yaml", "")
    schema = {**LABEL_SCHEMA, **(POINTER_SCHEMA if pointer else {})}
    return {
        "title": f"gearbox_sim_ros windows of {source.name}",
        "source": {"path": str(source), "kind": kind, "runs": len(runs)},
        "format": fmt,
        "layout": {
            "windows": f"windows/<case_id>.{'parquet' if fmt == 'parquet' else 'nc'}",
            "samples": "pointer into signals/<case_id>.*" if pointer else "inline",
            "splits": "splits.csv",
        },
        "window": {
            "window_s": window / fs, "hop_s": hop / fs, "window_samples": window,
            "hop_samples": hop, "sample_rate_hz": fs, "channels": list(channels),
            "channel_units": {c: _channel_unit(runs[0].index, c) for c in channels},
            "transition_policy": f"windows straddling a fault change are {TRANSITION_POLICY}",
            "dropped_transition": dropped_transition,
            "dropped_gap": dropped_gap,
        },  # fmt: skip
        "label_schema": {
            name: {"dtype": d, "unit": u, "description": text}
            for name, (d, u, text) in schema.items()
        },
        "classes": list(FAULT_TYPES),
        "counts": {
            "windows": int(sum(counts.values())),
            "per_class": dict(sorted(per_class.items())),
            "per_split": {s: per_split.get(s, 0) for s in SPLITS},
            "per_class_and_split": {
                cls: {s: counts.get((cls, s), 0) for s in SPLITS} for cls in sorted(per_class)
            },
            "runs_per_split": {s: sum(1 for r in runs if r.split == s) for s in SPLITS},
        },
        "splits": {
            "unit": "run (case): all windows of a run are in one split",
            "stratified_by": "the fault types a run goes through",
            "ratios": dict(zip(SPLITS, (float(r) for r in ratios), strict=True)),
            "seed": split_seed,
            "runs": {s: [r.case_id for r in runs if r.split == s] for s in SPLITS},
        },
        "varied": _varied(runs),
        "seeds": {"split_seed": split_seed, "run_seeds": sorted({r.seed for r in runs})},
        "versions": {
            "gearbox_sim_ros (export)": __version__,
            "gearbox_sim_ros (bags)": sorted(
                {r.index.metadata.get("gearbox_sim.version", "?") for r in runs}
            ),
            **{name: _dist_version(name) for name in
               ("numpy", "xarray", "pyarrow", "h5netcdf", "dask", "rosbags", "mcap")},
            "python": platform.python_version(),
        },  # fmt: skip
        "gearbox_config": yaml.safe_load(config_yaml) if config_yaml else None,
        "gearbox_config_note": "the first run's configuration; the runs differ in 'varied'",
        "not_included": "the realistic baseline (manufacturing errors, realistic sensor noise) "
        "does not exist in the model yet; noise, where present, is white",
    }


def data_card_markdown(card: dict[str, Any]) -> str:
    """The data card for people: the same facts as datacard.json."""
    w = card["window"]
    c = card["counts"]
    lines = [
        f"# {card['title']}",
        "",
        f"Source: `{card['source']['path']}` ({card['source']['kind']}, "
        f"{card['source']['runs']} runs). Format: {card['format']}, samples "
        f"{card['layout']['samples']}.",
        "",
        "## Windows",
        "",
        f"{w['window_s']:g} s windows ({w['window_samples']} samples) every {w['hop_s']:g} s "
        f"({w['hop_samples']} samples) at {w['sample_rate_hz']:g} Hz; channels "
        + ", ".join(f"{ch} ({u})" for ch, u in w["channel_units"].items())
        + f". {w['transition_policy'].capitalize()} ({w['dropped_transition']} dropped); "
        f"windows across a gap in the samples are dropped too ({w['dropped_gap']}).",
        "",
        "## What was varied",
        "",
    ]
    lines += [f"- {k}: {', '.join(str(v) for v in vals)}" for k, vals in card["varied"].items()]
    lines += ["", "## Counts (windows)", "", "| class | " + " | ".join(SPLITS) + " | all |",
              "|---|" + "---|" * (len(SPLITS) + 1)]  # fmt: skip
    for cls, row in c["per_class_and_split"].items():
        cells = " | ".join(str(row[s]) for s in SPLITS)
        lines.append(f"| {cls} | {cells} | {c['per_class'][cls]} |")
    lines.append(
        "| all | " + " | ".join(str(c["per_split"][s]) for s in SPLITS) + f" | {c['windows']} |"
    )
    s = card["splits"]
    lines += [
        "",
        "## Splits",
        "",
        f"Per {s['unit']}; stratified by {s['stratified_by']}; ratios "
        + ", ".join(f"{k} {v:g}" for k, v in s["ratios"].items())
        + f"; seed {s['seed']}. Runs per split: "
        + ", ".join(f"{k} {v}" for k, v in c["runs_per_split"].items())
        + " (the list is in datacard.json and splits.csv).",
        "",
        "## Label schema",
        "",
        "| column | type | unit | meaning |",
        "|---|---|---|---|",
    ]
    for name, d in card["label_schema"].items():
        lines.append(f"| {name} | {d['dtype']} | {d['unit']} | {d['description']} |")
    lines += [
        "| <channel> | list of float32 (inline) | see above | the window's samples |",
        "",
        "## Seeds and versions",
        "",
        f"Split seed {card['seeds']['split_seed']}; run seeds "
        + ", ".join(str(x) for x in card["seeds"]["run_seeds"])
        + ".",
        "",
    ]
    lines += [f"- {k}: {v}" for k, v in card["versions"].items()]
    lines += [
        "",
        "## Not included",
        "",
        card["not_included"] + ".",
        "",
        "## Gearbox configuration",
        "",
        card["gearbox_config_note"] + ":",
        "",
        "```yaml",
        yaml.safe_dump(card["gearbox_config"], sort_keys=False).rstrip(),
        "```",
        "",
    ]
    return "\n".join(lines)
