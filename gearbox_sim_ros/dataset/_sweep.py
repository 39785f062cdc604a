"""A whole sweep as one xarray Dataset with ``case`` as a dimension."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from ..recording.sweep import INDEX_JSON, STATUS_COMPLETE
from ._bag import bag_attrs, index_bag, lazy_variables

PER_CASE_ATTRS = ("config_yaml", "seed", "case_id", "scenario_yaml")


def sweep_entries(path: Path, include_incomplete: bool = False) -> list[dict[str, Any]]:
    """The index entries of a sweep directory (complete cases only by default)."""
    try:
        entries = json.loads((path / INDEX_JSON).read_text())["cases"]
    except (OSError, ValueError, KeyError) as error:
        raise ValueError(f"{path}: not a sweep directory ({INDEX_JSON}: {error})") from None
    if not include_incomplete:
        entries = [e for e in entries if e.get("status") == STATUS_COMPLETE]
    if not entries:
        raise ValueError(f"{path}: the sweep has no complete case")
    return entries


def _pad(values: np.ndarray, size: int, fill: Any) -> np.ndarray:
    out = np.full(size, fill, dtype=values.dtype)
    out[: len(values)] = values
    return out


def open_sweep(path: str | Path, *, block_seconds: float = 1.0) -> Any:
    """Every complete case of a sweep (its ``index.json``) as one Dataset.

    Dimensions ``case``, ``channel``, ``time`` (and ``fault_state``, padded
    per case with id -1). ``time`` and ``sample_index`` are shared, so every
    case must cover the same samples (same duration, no gaps); a sweep whose
    cases differ raises ValueError naming one that differs (open those with
    :func:`open_bag`). Per-case coordinates: ``case`` (id), ``seed``,
    ``label``, the index's parameters (``param_<name>``, NaN where a case does
    not set it), ``config_yaml``. Lazy like :func:`open_bag`: opening reads
    each bag once to index it, never keeps its samples.
    """
    import dask.array as da
    import xarray as xr

    if not block_seconds > 0:
        raise ValueError(f"block_seconds = {block_seconds!r} must be > 0")
    path = Path(path)
    entries = sweep_entries(path)
    cases = []  # (data_vars, coords, attrs) per case; lazy, no per-sample arrays in memory
    first = None
    for entry in entries:
        index = index_bag(path / entry["path"])
        if first is None:
            first = index
        elif not (
            np.array_equal(index.first_samples, first.first_samples)
            and np.array_equal(index.counts, first.counts)
        ):
            raise ValueError(
                f"{path}: case {entry['case_id']!r} covers {index.n_samples} samples in "
                f"{len(index.counts)} chunks, case {entries[0]['case_id']!r} {first.n_samples} in "
                f"{len(first.counts)} (a sweep opens as one array only when all cases cover the "
                "same samples; use open_bag per case)"
            )
        elif index.sample_rate != first.sample_rate:
            raise ValueError(f"{path}: case {entry['case_id']!r} has another sample rate")
        cases.append((*lazy_variables(index, block_seconds), bag_attrs(index)))
    assert first is not None
    ref_vars, ref_coords, ref_attrs = cases[0]
    n_states = max(len(c[0]["fault_state_id"][1]) for c in cases)
    data_vars: dict[str, Any] = {}
    for name, (dims, _, *attrs) in ref_vars.items():
        if dims == "fault_state":
            values = [c[0][name][1] for c in cases]
            if values[0].dtype == object:
                fill: Any = ""
            elif values[0].dtype.kind in "iu":
                fill = -1
            else:
                fill = np.nan
            stacked = np.stack([_pad(v, n_states, fill) for v in values])
            data_vars[name] = (("case", "fault_state"), stacked, *attrs)
        else:
            dims = (dims,) if isinstance(dims, str) else dims
            stacked = da.stack([c[0][name][1] for c in cases])
            data_vars[name] = (("case", *dims), stacked, *attrs)
    sample_index = first.sample_index()
    coords: dict[str, Any] = {
        "case": ("case", [e["case_id"] for e in entries]),
        "time": ("time", sample_index / first.sample_rate, {"units": "s"}),
        "sample_index": ("time", sample_index),
        "channel": ref_coords["channel"],
        "seed": ("case", np.array([int(c[2].get("seed", -1)) for c in cases])),
        "label": ("case", np.array([e.get("label", "") for e in entries], dtype=object)),
        "config_yaml": (
            "case", np.array([c[2].get("config_yaml", "") for c in cases], dtype=object),
        ),
    }  # fmt: skip
    for name, (dims, _, *attrs) in ref_coords.items():
        if name == "channel":
            continue
        coords[name] = (("case", dims), da.stack([c[1][name][1] for c in cases]), *attrs)
    params = sorted({k for e in entries for k in e.get("parameters", {})})
    for name in params:
        coords[f"param_{name}"] = (
            "case", np.array([float(e["parameters"].get(name, np.nan)) for e in entries]),
        )  # fmt: skip
    attrs: dict[str, Any] = {"sweep": str(path), "sample_rate": first.sample_rate}
    for key, value in ref_attrs.items():
        if key in PER_CASE_ATTRS or key == "bag":
            continue
        if all(c[2].get(key) == value for c in cases):
            attrs[key] = value
    return xr.Dataset(data_vars, coords=coords, attrs=attrs)
