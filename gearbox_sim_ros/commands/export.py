"""``gearbox-sim export``: windows with one label each, splits per run, a data card."""

from __future__ import annotations

import argparse

from ..dataset.export import DEFAULT_CHANNELS, FORMATS, INLINE_MAX_SAMPLES, export, parse_ratios


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "export",
        help="export a sweep or a bag as labelled windows (Parquet or NetCDF) with a data card",
        description="Cut every run of SWEEP_OR_BAG into windows of --window s every --hop s, "
        "one row per window with its label (fault type and sizes in SI), operating point, "
        "case id, seed and split; windows that straddle a fault change are dropped. Splits "
        "are drawn per run (never per window). Writes OUT/windows/, OUT/splits.csv, "
        "OUT/datacard.md and OUT/datacard.json; readable with pyarrow or xarray (h5netcdf) "
        "alone.",
    )
    parser.add_argument("source", metavar="SWEEP_OR_BAG", help="a sweep directory or a bag")
    parser.add_argument("--format", choices=FORMATS, required=True, help="output format")
    parser.add_argument("--window", type=float, required=True, metavar="S", help="window (s)")
    parser.add_argument("--hop", type=float, required=True, metavar="S", help="hop (s)")
    parser.add_argument("--out", metavar="DIR", required=True, help="export directory (new)")
    parser.add_argument(
        "--split", default="0.7,0.15,0.15", metavar="TRAIN,VAL,TEST",
        help="ratios of runs per split (default 0.7,0.15,0.15)",
    )  # fmt: skip
    parser.add_argument("--split-seed", type=int, default=0, help="seed of the split draw")
    parser.add_argument(
        "--channels", default=",".join(DEFAULT_CHANNELS), metavar="C1,C2,...",
        help="channels to export (default the four accelerometers; also mesh_force, "
        "mesh_stiffness, transmission_error, pinion_angle, tacho)",
    )  # fmt: skip
    parser.add_argument(
        "--samples", choices=("auto", "inline", "pointer"), default="auto",
        help=f"samples in each row (inline) or a pointer into signals/<case>.* (pointer); "
        f"auto: inline up to {INLINE_MAX_SAMPLES} samples per channel",
    )  # fmt: skip
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    card = export(
        args.source, args.out, fmt=args.format, window_s=args.window, hop_s=args.hop,
        ratios=parse_ratios(args.split), split_seed=args.split_seed,
        channels=[c for c in args.channels.split(",") if c], samples=args.samples,
    )  # fmt: skip
    counts = card["counts"]
    print(
        f"export {args.out}: {counts['windows']} windows from {card['source']['runs']} runs "
        f"({', '.join(f'{k} {v}' for k, v in counts['per_split'].items())}); "
        f"{card['window']['dropped_transition']} dropped across a fault change"
    )
    return 0
