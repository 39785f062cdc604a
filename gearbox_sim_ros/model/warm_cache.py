"""Compile and cache the kernels of given configurations ahead of their first use.

``scripts/setup.sh`` runs ``python -m gearbox_sim_ros.model.warm_cache
config/test_rig.yaml``, so the first start after installing loads compiled code
instead of spending seconds in numba. It goes through the public API (build a
simulator, advance one sample), so it warms whatever kernel the generator
produces today: the kernel's file name hashes its generated source, and no name
is written down here.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

from .config import ConfigError, GearboxConfig, load_config


def warm(configs: Sequence[GearboxConfig]) -> Iterator[tuple[Path, float]]:
    """Build each configuration's simulator and advance it one sample, healthy and
    with a bearing defect (each topology has a kernel without the bearings'
    defect law and one with it, see ``assemble.generate_source``; a defect set
    live then loads the second instead of compiling it).

    Yields each kernel file and the seconds it took (compiling, or loading the
    compiled copy when it is cached already).
    """
    from .simulator import GearboxSimulator  # numba and the kernel: only when asked

    for config in configs:
        defect = config.with_bearing_defect(kind="outer", width=1e-3, depth=0.1e-3)
        for variant in (config, defect):
            start = time.perf_counter()
            sim = GearboxSimulator(variant, warmup=0.0)
            sim.advance(1)
            yield sim.kernel_path, time.perf_counter() - start


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m gearbox_sim_ros.model.warm_cache",
        description="Compile and cache the kernel of the built-in gearbox and of each CONFIG.",
    )
    parser.add_argument("configs", nargs="*", metavar="CONFIG", help="model configuration YAML")
    args = parser.parse_args(argv)
    try:
        configs = [GearboxConfig(), *(load_config(path) for path in args.configs)]
    except ConfigError as error:
        print(f"warm_cache: error: {error}", file=sys.stderr)
        return 2
    names = [
        f"{name}{kind}" for name in ["built-in gearbox", *args.configs]
        for kind in ("", " (bearing defect law)")
    ]  # fmt: skip
    for name, (path, seconds) in zip(names, warm(configs), strict=True):
        print(f"{name}: {path.name} ready in {seconds:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
