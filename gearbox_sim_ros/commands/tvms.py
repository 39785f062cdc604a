"""``gearbox-sim tvms``: the mesh stiffness over one pinion revolution."""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys

from ..model import GearPairGeometry, MeshStiffness
from ._options import add_model_options, config_from_args


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "tvms",
        help="time-varying mesh stiffness over one pinion revolution",
        description="Potential-energy mesh stiffness of the configured pair, "
        "healthy or with the spall given by the options (a spall on the gear, "
        "--spall-gear gear: over one gear revolution).",
    )
    add_model_options(parser)
    parser.add_argument(
        "--points-per-period", type=int, default=200, help="table points per mesh period"
    )
    parser.add_argument("--json", action="store_true", help="print inputs and results as JSON")
    parser.add_argument(
        "--csv", metavar="FILE",
        help="write pinion (for a gear spall: gear) angle (rad), stiffness (N/m)",
    )  # fmt: skip
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    config = config_from_args(args)
    if args.points_per_period < 8:
        print(
            f"gearbox-sim tvms: error: --points-per-period = {args.points_per_period} is out "
            "of range: allowed >= 8",
            file=sys.stderr,
        )
        return 2
    geometry = GearPairGeometry.from_config(config.gears)
    spall = config.fault.spall
    others = any(getattr(config.fault, n).active
                 for n in ("tooth_crack", "tooth_chip", "missing_tooth"))  # fmt: skip
    # a spall on the gear alone: the table over one gear revolution (it meets the
    # pinion once per gear revolution)
    over_gear = spall.active and spall.gear == "gear" and not others
    try:  # the spall and the pinion tooth faults of the configuration
        mesh = MeshStiffness.from_config(config)
        if over_gear:
            table = mesh.gear_table(spall, points_per_period=args.points_per_period)
        else:
            table = mesh.table(None, points_per_period=args.points_per_period, faults=config.fault)
    except ValueError as error:  # a gear tooth's fault is not periodic in one revolution
        print(f"gearbox-sim tvms: error: {error}", file=sys.stderr)
        return 2
    if args.csv:
        with open(args.csv, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["gear_angle_rad" if over_gear else "pinion_angle_rad",
                             "mesh_stiffness_n_per_m"])  # fmt: skip
            for angle, k in zip(table.angle, table.stiffness, strict=True):
                writer.writerow([f"{angle:.9g}", f"{k:.9g}"])
    result = {
        "inputs": {
            "gears": dataclasses.asdict(config.gears),
            "material": dataclasses.asdict(config.material),
            "bore_radius": {
                "pinion": config.gears.pinion.bore_radius,
                "gear": config.gears.gear.bore_radius,
            },
            "fault": dataclasses.asdict(config.fault.spall),
        },
        "contact_ratio": geometry.contact_ratio,
        "mean_stiffness": table.mean,
        "max_stiffness": table.max,
        "min_stiffness": table.min,
        "points": len(table.angle),
        "over": "gear revolution" if over_gear else "pinion revolution",
    }
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print(
            f"contact ratio {geometry.contact_ratio:.5f}; mesh stiffness mean {table.mean:.4e}, "
            f"max {table.max:.4e}, min {table.min:.4e} N/m"
        )
    return 0
