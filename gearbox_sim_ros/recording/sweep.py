"""Datasets: a grid (or list) of cases, one labelled bag per case, plus an index.

Each case is the base configuration with some live parameters set (in their
own units, e.g. ``spall_width_mm``) and optionally another seed, duration or
scenario. Cases run in worker processes; the index (``index.json`` and/or
``index.csv`` in the output directory) is rewritten after every case.

Resuming: a case counts as done only when the index says ``complete``, which
it says only after the case's bag was closed. Running the same sweep again
skips those; any other case directory left behind (an interrupted or killed
run) is removed and the case is generated again.
"""

from __future__ import annotations

import csv
import dataclasses
import itertools
import json
import multiprocessing
import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ..model.config import ConfigError, GearboxConfig, load_config
from ..model.simulator import SimulationError
from ..scenario import LIVE_PARAMETERS, apply_live_values, parse_scenario
from ..session import SessionOptions
from ..stream import fault_label_text

INDEX_JSON = "index.json"
INDEX_CSV = "index.csv"
STATUS_COMPLETE = "complete"

#: the paper's Fig. 17 grid: spall width x crack angle, paper spall 2 mm long, 1 mm deep
PRESETS: dict[str, dict[str, list[float]]] = {
    "fig17": {
        "spall_width_mm": [0.0, 10.0, 20.0, 40.0],
        "crack_angle_deg": [0.0, 30.0, 60.0, 90.0],
    },
}
#: spall sizes used when a case sets only some of them (physics.md section 3)
PAPER_SPALL_MM = {"spall_length_mm": 2.0, "spall_width_mm": 20.0, "spall_depth_mm": 1.0}


@dataclass(frozen=True)
class Case:
    """One bag of the dataset."""

    id: str
    values: dict[str, float]  # live parameters, in their own units
    seed: int | None = None
    duration: float | None = None  # s; None = the sweep's duration
    scenario: Any = None  # parsed scenario YAML (list of events) or None
    labels: dict[str, Any] = field(default_factory=dict)


def _fmt(value: float) -> str:
    return f"{value:g}"


def grid_cases(
    axes: Mapping[str, Sequence[float]], seeds: Sequence[int] | None = None
) -> list[Case]:
    """The cartesian product of the axes (first axis varies slowest), times the seeds."""
    for name in axes:
        if name not in LIVE_PARAMETERS:
            raise ConfigError(
                f"unknown sweep parameter {name!r}: allowed names are {', '.join(LIVE_PARAMETERS)}"
            )
    names = list(axes)
    cases: list[Case] = []
    seed_list: list[int | None] = list(seeds) if seeds else [None]
    for i, (combo, seed) in enumerate(
        itertools.product(itertools.product(*(axes[n] for n in names)), seed_list)
    ):
        values = dict(zip(names, (float(v) for v in combo), strict=True))
        parts = [f"{n}-{_fmt(v)}" for n, v in values.items()]
        if seed is not None:
            parts.append(f"seed-{seed}")
        cases.append(Case(f"{i:03d}_" + "_".join(parts) if parts else f"{i:03d}", values, seed))
    return cases


def load_cases(path: str | Path) -> list[Case]:
    """Cases from YAML: a list (or ``{cases: [...]}``) of mappings with ``set``
    (live parameters), and optionally ``id``, ``seed``, ``duration`` (s),
    ``scenario`` (a list of events, see :mod:`gearbox_sim_ros.scenario`) and
    ``labels`` (free-form, copied to the index)."""
    try:
        data = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as error:
        raise ConfigError(f"cases file {str(path)!r} cannot be read: {error}") from None
    if isinstance(data, Mapping):
        data = data.get("cases")
    if not isinstance(data, list) or not data:
        raise ConfigError(f"cases file {str(path)!r} must hold a non-empty list of cases")
    cases = []
    for i, raw in enumerate(data):
        where = f"{path}: case {i}"
        if not isinstance(raw, Mapping):
            raise ConfigError(f"{where} must be a mapping, got {raw!r}")
        values = raw.get("set") or {}
        if not isinstance(values, Mapping):
            raise ConfigError(f"{where}: 'set' must map live parameters to values")
        for name in values:
            if name not in LIVE_PARAMETERS:
                raise ConfigError(
                    f"{where}: unknown parameter {name!r}: allowed names are "
                    + ", ".join(LIVE_PARAMETERS)
                )
        case_id = str(raw.get("id") or f"{i:03d}")
        if "/" in case_id or case_id in ("", ".", ".."):
            raise ConfigError(f"{where}: id {case_id!r} must be a plain directory name")
        cases.append(
            Case(
                case_id,
                {k: float(v) for k, v in values.items()},
                raw.get("seed"),
                raw.get("duration"),
                raw.get("scenario"),
                dict(raw.get("labels") or {}),
            )  # fmt: skip
        )
    ids = [c.id for c in cases]
    if len(set(ids)) != len(ids):
        raise ConfigError(f"cases file {str(path)!r}: case ids must be unique")
    return cases


def case_config(base: GearboxConfig, case: Case) -> GearboxConfig:
    """The case's configuration: the base with its live values (and seed) applied.

    Like the command line, a spall given by only some of its sizes takes the
    paper's sizes for the others.
    """
    values = dict(case.values)
    spall_given = [k for k in PAPER_SPALL_MM if k in values]
    if spall_given and not base.fault.spall.active:
        values = {**{k: v for k, v in PAPER_SPALL_MM.items() if k not in values}, **values}
    config = apply_live_values(base, values)
    if case.seed is not None:
        config = config.replace(signal=dataclasses.replace(config.signal, seed=int(case.seed)))
    return config


# ------------------------------------------------------------------ workers

_STOP: Any = None  # multiprocessing.Event shared with the workers


def _init_worker(stop: Any) -> None:
    import signal

    global _STOP
    _STOP = stop
    # the parent turns Ctrl-C into the stop event; a worker must not die mid-record
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def run_case(job: dict[str, Any]) -> dict[str, Any]:
    """Generate one case's bag (in a worker); returns its index entry."""
    from .bag_writer import RecordingError
    from .generate import generate_bag

    case = Case(**job["case"])
    base = load_config(job["config_path"]) if job["config_path"] else GearboxConfig()
    entry = index_entry(case, base, job["out"], job["duration"])
    start = time.perf_counter()
    path = Path(job["out"]) / case.id
    try:
        config = case_config(base, case)
        scenario = parse_scenario(case.scenario, config) if case.scenario else None
        result = generate_bag(
            path, config, case.duration or job["duration"],
            options=SessionOptions(**job["options"]), scenario=scenario,
            scenario_text=yaml.safe_dump(case.scenario) if case.scenario else None,
            split_duration=job["split_duration"], split_size_bytes=job["split_size_bytes"],
            compression=job["compression"],
            extra_metadata={"case_id": case.id, "case_values": json.dumps(case.values),
                            "case_labels": json.dumps(case.labels)},
            stop=(lambda: _STOP is not None and _STOP.is_set()),
        )  # fmt: skip
        entry["status"] = "interrupted" if result.interrupted else STATUS_COMPLETE
        entry["duration_s"] = result.duration
        entry["messages"] = result.messages
    except (ConfigError, RecordingError, SimulationError, ValueError) as error:
        entry["status"] = "failed"
        entry["error"] = str(error)
    entry["elapsed_s"] = round(time.perf_counter() - start, 3)
    return entry


def index_entry(case: Case, base: GearboxConfig, out: str, duration: float) -> dict[str, Any]:
    try:
        config = case_config(base, case)
        label = fault_label_text(config)
        seed = config.signal.seed
    except ConfigError as error:
        label, seed = f"invalid: {error}", case.seed
    return {
        "case_id": case.id,
        "status": "pending",
        "path": case.id,
        "label": label,
        "parameters": dict(case.values),
        "seed": seed,
        "duration_s": case.duration or duration,
        "labels": dict(case.labels),
        "messages": 0,
        "elapsed_s": 0.0,
        "error": "",
    }


# ------------------------------------------------------------------ index


def read_index(out: Path) -> dict[str, dict[str, Any]]:
    """Entries of an existing ``index.json`` by case id (empty if there is none)."""
    try:
        data = json.loads((out / INDEX_JSON).read_text())
    except (OSError, ValueError):
        return {}
    return {e["case_id"]: e for e in data.get("cases", [])}


def write_index(out: Path, entries: list[dict[str, Any]], formats: Sequence[str]) -> None:
    """Rewrite the index files atomically (a crash never leaves half an index)."""
    # index.json is always written, whatever the formats: it is what resuming reads
    tmp = out / (INDEX_JSON + ".tmp")
    tmp.write_text(json.dumps({"version": 1, "cases": entries}, indent=1))
    tmp.replace(out / INDEX_JSON)
    if "csv" in formats:
        params = sorted({k for e in entries for k in e["parameters"]})
        columns = ["case_id", "status", "path", "label", "seed", "duration_s", "messages",
                   "elapsed_s", *params, "labels", "error"]  # fmt: skip
        tmp = out / (INDEX_CSV + ".tmp")
        with tmp.open("w", newline="") as f:
            writer = csv.DictWriter(f, columns)
            writer.writeheader()
            for e in entries:
                row = {k: e.get(k, "") for k in columns if k not in params}
                row.update({p: e["parameters"].get(p, "") for p in params})
                row["labels"] = json.dumps(e.get("labels") or {})
                writer.writerow(row)
        tmp.replace(out / INDEX_CSV)


@dataclass
class SweepResult:
    out: Path
    entries: list[dict[str, Any]]
    ran: int
    skipped: int
    elapsed: float
    interrupted: bool = False

    @property
    def failed(self) -> list[dict[str, Any]]:
        return [e for e in self.entries if e["status"] != STATUS_COMPLETE]


def run_sweep(
    out: str | Path,
    cases: list[Case],
    duration: float,
    *,
    config_path: str | None = None,
    options: SessionOptions | None = None,
    workers: int = 2,
    split_duration: float = 0.0,
    split_size_bytes: int = 0,
    compression: str | None = None,
    index_formats: Sequence[str] = ("json", "csv"),
    progress: bool = True,
    stop: Callable[[], bool] | None = None,
) -> SweepResult:
    """Run the cases not yet complete in ``out`` over ``workers`` processes.

    ``stop`` is polled while waiting: when true, running cases finish their
    current chunk and close their bags (marked ``interrupted``), the rest are
    not started, and the index is written.
    """
    if workers < 1:
        raise ValueError(f"workers = {workers} must be >= 1")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    base = load_config(config_path) if config_path else GearboxConfig()
    options = options or SessionOptions()
    previous = read_index(out)
    entries: dict[str, dict[str, Any]] = {}
    todo: list[Case] = []
    for case in cases:
        old = previous.get(case.id)
        done = (
            old is not None
            and old.get("status") == STATUS_COMPLETE
            and (out / case.id / "metadata.yaml").is_file()
        )
        if done:
            entries[case.id] = old
        else:
            entries[case.id] = index_entry(case, base, str(out), duration)
            # a half-written case (killed or interrupted) is redone from scratch
            shutil.rmtree(out / case.id, ignore_errors=True)
            todo.append(case)
    order = [c.id for c in cases]
    write_index(out, [entries[i] for i in order], index_formats)
    start = time.perf_counter()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(cases), initial=len(cases) - len(todo), unit="case", desc="sweep")
    interrupted = False
    if todo:
        ctx = multiprocessing.get_context("spawn")
        stop_event = ctx.Event()
        jobs = [
            {
                "case": asdict(case),
                "out": str(out),
                "duration": duration,
                "config_path": config_path,
                "options": asdict(options),
                "split_duration": split_duration,
                "split_size_bytes": split_size_bytes,
                "compression": compression,
            }  # fmt: skip
            for case in todo
        ]
        with ProcessPoolExecutor(
            max_workers=min(workers, len(jobs)), mp_context=ctx,
            initializer=_init_worker, initargs=(stop_event,),
        ) as pool:  # fmt: skip
            pending: set[Future] = {pool.submit(run_case, job) for job in jobs}
            while pending:
                finished, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                for future in finished:
                    if future.cancelled():
                        continue
                    entry = future.result()
                    entries[entry["case_id"]] = entry
                    write_index(out, [entries[i] for i in order], index_formats)
                    if bar is not None:
                        bar.update(1)
                if stop is not None and stop() and not interrupted:
                    interrupted = True
                    stop_event.set()
                    for future in pending:
                        future.cancel()
    if bar is not None:
        bar.close()
    write_index(out, [entries[i] for i in order], index_formats)
    return SweepResult(
        out, [entries[i] for i in order], len(todo), len(cases) - len(todo),
        time.perf_counter() - start, interrupted,
    )  # fmt: skip
