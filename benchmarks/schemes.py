"""The integration schemes' speed side by side in one run (issue 14 item 2).

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/schemes.py                      # ~1 min
    python benchmarks/schemes.py --rounds 20 --seconds 2

Three integrators on the realistic default (1500 rpm, 20 N m, 51.2 kHz), in
chunks of 0.1 s, alternating in rounds (each round in another order) so that
the shared machine's load falls on all alike:

- **frozen**: the integrator of the day issue 14 was filed
  (``benchmarks/frozen/dynamics_before_issue8.py``, driven as
  ``before_after.py`` drives it). It runs the model of that day: linear
  bearings and one mesh spring, no ball-by-ball contact, no per-pair mesh.
- **rk4**: today's kernel at today's default (``numerics.scheme: rk4``, 102.4 kHz,
  contact events taken again in ``numerics.event_substeps`` = 3 sub-steps).
- **lawson**: the same kernel with the resonators' mounts solved exactly
  (``numerics.scheme: lawson``, 76.8 kHz at 51.2 kHz output).
- **rk4-plain**, **lawson-plain**: both with ``event_substeps: 1`` (no step
  taken again: what the events cost).

The figure is CPU time (``time.process_time``) per simulated second, median
over the rounds, and each round's ratios (median and quartiles). It prints
figures; it asserts nothing.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator

sys.path.insert(0, str(Path(__file__).resolve().parent))

from before_after import BeforeSimulator, _load_frozen, cpu_per_simulated_second  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=12)
    parser.add_argument("--seconds", type=float, default=1.0, help="simulated s per round each")
    args = parser.parse_args()
    BeforeSimulator.frozen = _load_frozen()
    config = GearboxConfig()
    lawson = config.with_numerics(scheme="lawson")
    sims = {
        "frozen": BeforeSimulator(config),
        "rk4": GearboxSimulator(config),
        "lawson": GearboxSimulator(lawson),
        "rk4-plain": GearboxSimulator(config.with_numerics(event_substeps=1)),
        "lawson-plain": GearboxSimulator(lawson.with_numerics(event_substeps=1)),
    }
    for sim in sims.values():
        sim.advance(5120)  # compiled, loaded, warm
    costs: dict[str, list[float]] = {name: [] for name in sims}
    names = list(sims)
    for i in range(args.rounds):
        order = names[i % len(names):] + names[: i % len(names)]
        for name in order:
            costs[name].append(cpu_per_simulated_second(sims[name], args.seconds)[0])
    print(f"realistic default, 51.2 kHz, {args.rounds} rounds x {args.seconds:g} s simulated each")
    for name, sim in sims.items():
        rate = sim.sampling.model_rate / 1e3
        median = statistics.median(costs[name])
        print(f"  {name:12s} ({rate:5.1f} kHz): {median * 1e3:6.2f} ms CPU per simulated "
              f"second, {1 / median:5.1f}x real time")  # fmt: skip
    pairs = (("rk4", "lawson"), ("frozen", "lawson"), ("frozen", "rk4"),
             ("rk4-plain", "rk4"), ("lawson-plain", "lawson"))  # fmt: skip
    for a, b in pairs:
        ratios = [x / y for x, y in zip(costs[a], costs[b], strict=True)]
        q = statistics.quantiles(ratios, n=4)
        print(f"  speed {b} / {a}: median {statistics.median(ratios):.3f} "
              f"(quartiles {q[0]:.3f} .. {q[2]:.3f})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
