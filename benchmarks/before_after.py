"""The model's speed before and after issue 8, side by side in one run.

Run (after ``bash scripts/setup.sh``)::

    source scripts/env.sh
    python benchmarks/before_after.py                 # ~15 s
    python benchmarks/before_after.py --rounds 20 --seconds 1

"Before" is the integrator as it was (``benchmarks/frozen/dynamics_before_issue8.py``,
a frozen copy of ``model/dynamics.py`` at d41b326: no divergence guard) driven
the way the simulator drove it (no state copy per chunk); "after" is today's
:class:`GearboxSimulator`, whose kernel (generated from the model's elements
since issue 9) checks every output sample and whose chunks keep a copy of the
state to go back to. Both run the paper's default
case (1500 rpm, 20 N m, 51.2 kHz; the step choice keeps its 2 steps of
9.77 us, so the difference is the guard and its bookkeeping), in chunks of
0.1 s as ``gearbox-sim bench`` does, alternating in rounds so that the
machine's load (shared, noisy) falls on both alike. Each round simulates
``--seconds`` with each; the figure is CPU time (``time.process_time``) per
simulated second, median over the rounds, and the ratio after / before per
round (median, and the spread). The samples of both are compared: bit for bit
until issue 9; since, the generated kernel rounds differently (within 1e-9).
It prints figures; it asserts nothing.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator

sys.path.insert(0, str(Path(__file__).resolve().parent))

import frozen_dynamics  # noqa: E402  (only its parameter vector, the pre-issue-8 layout)

FROZEN = Path(__file__).resolve().parent / "frozen" / "dynamics_before_issue8.py"


def _load_frozen():
    spec = importlib.util.spec_from_file_location("dynamics_before_issue8", FROZEN)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


class BeforeSimulator(GearboxSimulator):
    """Today's simulator with the chunk integration as it was before issue 8."""

    frozen = None

    def _integrate(self, n_samples: int, record_states: bool) -> tuple[np.ndarray, np.ndarray]:
        # the frozen kernel's own parameter vector; state, phases, table, ball
        # offsets and filter history are laid out as the paper's description has
        # them (18 DOF in the same order, 3 phases, 9 raw channels)
        frozen = self.frozen
        if getattr(self, "_frozen_params", None) is None:
            self._frozen_params = frozen_dynamics.parameter_vector(
                self.config, self.healthy_mean_stiffness
            )
        out = np.empty((n_samples, frozen.N_RAW))
        states = np.empty((n_samples if record_states else 0, frozen.N_STATE + frozen.N_PHASES))
        frozen.advance(
            self._y, self._phases, self._frozen_params, self._table_values[0],
            self._ball_cos[0], self._ball_sin[0], self._time_step, self._sampling.down,
            n_samples, self._fir[0], self._history, self._history_pos, out, states,
        )  # fmt: skip
        return out, states


def cpu_per_simulated_second(sim: GearboxSimulator, seconds: float) -> tuple[float, np.ndarray]:
    n = round(0.1 * sim.sample_rate)
    chunks = max(1, round(seconds / 0.1))
    start = time.process_time()
    first = None
    for _ in range(chunks):
        chunk = sim.advance(n)
        if first is None:
            first = chunk.accel
    return (time.process_time() - start) / (chunks * 0.1), first


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=30)
    parser.add_argument("--seconds", type=float, default=5.0, help="simulated s per round each")
    args = parser.parse_args()
    BeforeSimulator.frozen = _load_frozen()
    config = GearboxConfig()
    before = BeforeSimulator(config)
    after = GearboxSimulator(config)
    # compiled and warm; and the same samples from the same start
    b0, a0 = before.advance(5120).accel, after.advance(5120).accel
    identical = bool(np.array_equal(b0, a0))
    t_before, t_after, ratios = [], [], []
    for i in range(args.rounds):
        pair = []
        for sim in (before, after) if i % 2 == 0 else (after, before):
            cost, _ = cpu_per_simulated_second(sim, args.seconds)
            pair.append((sim is after, cost))
        cost_before = next(c for is_after, c in pair if not is_after)
        cost_after = next(c for is_after, c in pair if is_after)
        t_before.append(cost_before)
        t_after.append(cost_after)
        ratios.append(cost_after / cost_before)
    q = statistics.quantiles(ratios, n=4)
    print(f"paper's default case, {args.rounds} rounds x {args.seconds:g} s simulated each")
    print(f"  samples before/after identical bit for bit: {identical}; largest difference "
          f"{np.max(np.abs(b0 - a0)) / np.max(np.abs(b0)):.2e} of the peak")  # fmt: skip
    print(f"  CPU per simulated second, median: before {np.median(t_before) * 1e3:.2f} ms, "
          f"after {np.median(t_after) * 1e3:.2f} ms")  # fmt: skip
    print(f"  real-time factor, median: before {1 / np.median(t_before):.1f}x, "
          f"after {1 / np.median(t_after):.1f}x")  # fmt: skip
    ratio = statistics.median(ratios)
    print(f"  after / before per round: median {ratio:.4f} (quartiles {q[0]:.4f} .. "
          f"{q[2]:.4f}); the guard (and, since issue 9, the generated kernel) cost "
          f"{100 * (ratio - 1):+.2f} %")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
