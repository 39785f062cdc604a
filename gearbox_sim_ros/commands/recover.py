"""``gearbox-sim recover``: make a bag readable after its writer was killed."""

from __future__ import annotations

import argparse
import sys

from ..recording.bag_writer import RecordingError
from ..recording.recover import describe, recover_bag


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "recover",
        help="rebuild a readable bag from what a killed recorder left on disk",
        description="Rebuild a rosbag2 MCAP bag whose writer was killed or ran out of disk: "
        "complete files are kept, the unfinished one is read up to its last complete record "
        "and rewritten with summary and footer, and metadata.yaml is written. In place, or "
        "with --out into a new directory (SRC is then left as it is): the way after a full "
        "disk.",
    )
    parser.add_argument("bag", metavar="SRC", help="bag directory")
    parser.add_argument(
        "--out", metavar="DST", help="rebuild into this new directory instead of in place"
    )
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    try:
        report = recover_bag(args.bag, args.out)
    except RecordingError as error:
        print(f"gearbox-sim recover: error: {error}", file=sys.stderr)
        return 1
    print(describe(report))
    return 0
