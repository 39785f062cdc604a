"""The kernel with and without the bearings' defect law, side by side in one run.

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/kernel_variants.py                  # ~20 s
    python benchmarks/kernel_variants.py --rounds 20 --seconds 2

Each topology has two kernels (``assemble.generate_source``): one whose
bearings carry the defect law (slip walk, defect positions, per-ball drop;
taken only while a defect is active) and one with the healthy law alone,
which a simulator runs while no defect is active. Both are driven here from
the same state with the same arguments (realistic default, 51.2 kHz, healthy,
chunks of 0.1 s), alternating in rounds; the figure is CPU time
(``time.process_time``) per simulated second, median over the rounds, and the
per-round ratio. The samples of both are compared bit for bit. It prints
figures; it asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model.assemble import kernel_for


def run(sim: GearboxSimulator, defect_law: bool, seconds: float) -> tuple[float, np.ndarray]:
    """CPU s per simulated s on the given kernel, from a copy of the same start."""
    start = sim.checkpoint()
    # the benchmark's one liberty
    sim._kernel = kernel_for(sim.description, defect_law, sim.config.numerics.event_substeps)
    n = round(0.1 * sim.sample_rate)
    chunks = max(1, round(seconds / 0.1))
    t0 = time.process_time()
    first = sim.advance(n).accel
    for _ in range(chunks - 1):
        sim.advance(n)
    cost = (time.process_time() - t0) / (chunks * 0.1)
    sim.restore(start)
    return cost, first


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=10)
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated s per round each")
    args = parser.parse_args()
    sim = GearboxSimulator(GearboxConfig())
    for law in (False, True):
        run(sim, law, 0.1)  # compiled, loaded, warm
    costs: dict[bool, list[float]] = {False: [], True: []}
    samples = {}
    for i in range(args.rounds):
        for law in (False, True) if i % 2 == 0 else (True, False):
            cost, samples[law] = run(sim, law, args.seconds)
            costs[law].append(cost)
    ratios = [full / lean for full, lean in zip(costs[True], costs[False], strict=True)]
    q = statistics.quantiles(ratios, n=4) if len(ratios) > 1 else [ratios[0]] * 3
    print(f"realistic default, healthy, {args.rounds} rounds x {args.seconds:g} s simulated each")
    print(f"  with the defect law:   {statistics.median(costs[True]) * 1e3:6.2f} ms CPU per "
          "simulated second")  # fmt: skip
    print(f"  healthy law alone:     {statistics.median(costs[False]) * 1e3:6.2f} ms")
    print(f"  speed-up per round: median {statistics.median(ratios):.3f} "
          f"(quartiles {q[0]:.3f} .. {q[2]:.3f})")  # fmt: skip
    print(f"  samples bit for bit the same: {bool(np.array_equal(samples[False], samples[True]))}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
