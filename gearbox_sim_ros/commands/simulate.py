"""``gearbox-sim simulate``: run the model offline and save every channel."""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import queue
import sys
import threading
import time
from pathlib import Path

import numpy as np

from ..analysis import indicators
from ..model import GearboxSimulator, SimulationChunk
from ..model.config import ConfigError
from ..model.drivetrain import studied_pinion_torque
from ..model.manufacturing import manufacturing_summary
from ._options import add_model_options, config_from_args


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "simulate",
        help="simulate the gearbox and save the signals (.npz)",
        description="Simulate DURATION seconds of the model (the paper's 18-DOF gearbox, or "
        "the gear train of --config, e.g. config/test_rig.yaml) and write all output "
        "channels with their sample rate to an .npz file numpy reads.",
    )
    add_model_options(parser)
    parser.add_argument("--duration", type=float, required=True, help="simulated time (s)")
    parser.add_argument("--out", metavar="FILE", help="output .npz file")
    parser.add_argument("--json", action="store_true", help="print a JSON summary")
    parser.set_defaults(func=run)


def summary(sim: GearboxSimulator, chunk: SimulationChunk, elapsed: float) -> dict:
    """RMS per channel, mean mesh force and the characteristic frequencies."""
    config = sim.config
    rms = {
        name: float(indicators.rms(values))
        for name, values in chunk.channels().items()
        if name not in ("pinion_angle", "tacho")
    }
    duration = chunk.n_samples / chunk.sample_rate
    return {
        "duration_s": duration,
        "sample_rate_hz": chunk.sample_rate,
        "samples": chunk.n_samples,
        # the integrator's own rate and how the output is made from it (model/numerics.py)
        "model_rate_hz": sim.sampling.model_rate,
        "integration_scheme": config.numerics.scheme,
        "resampling_up_down": [sim.sampling.up, sim.sampling.down],
        "filter_delay_s": sim.filter_delay,
        "rms": rms,
        "mean_mesh_force_n": float(chunk.mesh_force.mean()),
        "static_mesh_force_n": studied_pinion_torque(config) / sim.geometry.base_radius1,
        "characteristic_frequencies_hz": sim.characteristic_frequencies(),
        "operating": dataclasses.asdict(config.operating),
        "fault": dataclasses.asdict(config.fault),
        "manufacturing": manufacturing_summary(config),
        "noise_std": config.signal.noise_std,
        "real_time_factor": duration / elapsed,
    }


#: the whole run's channels, in the order of SimulationChunk's fields
RUN_FIELDS = (
    "accel", "mesh_force", "mesh_stiffness", "transmission_error", "pinion_angle", "tacho",
)  # fmt: skip


def run_whole(
    sim: GearboxSimulator, duration: float, chunk_samples: int = 51200
) -> SimulationChunk:
    """``sim.run(duration)`` (the same chunks, the same samples bit for bit), each
    chunk copied into the whole run's arrays by a second thread while the kernel,
    which releases the GIL, simulates the next one.

    Why: the first touch of the output's memory (~100 MB for 30 s) costs a tenth
    of the run's time on this machine, and ``sim.run`` pays it once more when it
    joins the chunks; here it runs beside the kernel, on the other core.
    """
    n_total = max(1, round(duration * sim.sample_rate))
    first = sim.advance(min(chunk_samples, n_total))
    whole = {
        name: np.empty((n_total, *getattr(first, name).shape[1:]), getattr(first, name).dtype)
        for name in RUN_FIELDS
    }
    pending: queue.Queue[SimulationChunk | None] = queue.Queue(maxsize=4)
    failed: list[BaseException] = []

    def copy_chunks() -> None:
        while (chunk := pending.get()) is not None:
            if failed:
                continue  # drain, so that the producer never blocks on a full queue
            try:
                at = chunk.first_sample_index - first.first_sample_index
                for name in RUN_FIELDS:
                    whole[name][at : at + chunk.n_samples] = getattr(chunk, name)
            except BaseException as error:  # noqa: BLE001 - raised again in the caller
                failed.append(error)

    copier = threading.Thread(target=copy_chunks, name="simulate_copy", daemon=True)
    copier.start()
    try:
        pending.put(first)
        done = first.n_samples
        while done < n_total and not failed:
            chunk = sim.advance(min(chunk_samples, n_total - done))
            pending.put(chunk)
            done += chunk.n_samples
    finally:
        pending.put(None)
        copier.join()
    if failed:
        raise failed[0]
    return SimulationChunk(
        first_sample_index=first.first_sample_index, sample_rate=first.sample_rate, **whole
    )


def output_path(out: str) -> Path:
    """The file ``np.savez`` really writes (it appends ``.npz``), checked before a run.

    Raises :class:`ConfigError` when its directory does not exist or is not
    writable, or when the path is a directory.
    """
    path = Path(out if out.endswith(".npz") else out + ".npz")
    parent = path.parent
    if not parent.is_dir():
        raise ConfigError(f"--out = {out!r}: directory {str(parent)!r} does not exist")
    if path.is_dir():
        raise ConfigError(f"--out = {out!r}: {str(path)!r} is a directory")
    if not os.access(parent, os.W_OK):
        raise ConfigError(f"--out = {out!r}: directory {str(parent)!r} is not writable")
    return path


def run(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    if not 0 < args.duration <= 3600:
        raise ConfigError(
            f"--duration = {args.duration} is out of range: allowed 0 < value <= 3600 s"
        )
    out = output_path(args.out) if args.out else None
    sim = GearboxSimulator(config)
    start = time.perf_counter()
    chunk = run_whole(sim, args.duration)
    elapsed = time.perf_counter() - start
    if out is not None:
        np.savez(
            out,
            sample_rate=chunk.sample_rate,
            first_sample_index=chunk.first_sample_index,
            config_yaml=config.to_yaml(),
            **chunk.channels(),
        )
    result = summary(sim, chunk, elapsed)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        rms = ", ".join(f"{k} {v:.4g}" for k, v in result["rms"].items())
        print(
            f"simulated {result['duration_s']:.3f} s at {chunk.sample_rate:g} Hz "
            f"({result['real_time_factor']:.1f}x real time); RMS: {rms}"
        )
    if out is not None:
        # the path really written (numpy adds .npz), on stderr with --json so stdout stays JSON
        print(f"wrote {out}", file=sys.stderr if args.json else sys.stdout)
    return 0
