"""Speed of the generated element kernel against the frozen hand-inlined one.

Both kernels (the compiled stepper calls, without the chunk bookkeeping
around them, which is the same for either) advance the paper's default case
(healthy, 1500 rpm, 20 N m, 51.2 kHz) from the same state, in alternating
rounds of 0.1 s chunks in this one process, so both meet the same machine
load. Prints the CPU time per simulated second of each, their ratio, and how
far their samples lie apart (the same equations up to issue 10: rounding-level
differences; since its per-pair contact the mesh law differs, see
``benchmarks/per_pair_contact.py`` for that change's before/after).

    python benchmarks/element_kernel.py [--rounds 8] [--chunks 10]

It asserts nothing: these machines are shared and noisy.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import frozen_dynamics as frozen  # noqa: E402

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator  # noqa: E402
from gearbox_sim_ros.model.numerics import DISPLACEMENT_BOUND  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--chunks", type=int, default=10, help="0.1 s chunks per round")
    args = parser.parse_args()

    config = GearboxConfig()
    sim = GearboxSimulator(config)
    start = sim.checkpoint()
    sig = config.signal
    n = round(0.1 * sig.sample_rate)

    # the frozen kernel's own copies of the state, parameters and filter
    p_old = frozen.parameter_vector(config, sim.healthy_mean_stiffness)
    table = np.ascontiguousarray(sim.stiffness_table.stiffness)
    angles = 2.0 * np.pi * np.arange(config.bearing.balls) / config.bearing.balls
    cos_off, sin_off = np.cos(angles), np.sin(angles)
    if sim.sampling.up != 1:
        raise SystemExit("the frozen kernel decimates by whole steps only: use a rate with up = 1")
    fir = sim._fir[0]  # the one phase of an integer decimation
    y_old = start.y.copy()
    # the frozen code's phases: pinion, cage 1, cage 2, a spare slot (the
    # generated kernel also has the gear shaft's since issue 10)
    named = [sim.description.phase_index(name) for name in ("shaft1", "cage1", "cage2")]
    phases_old = np.concatenate([start.phases[named], [0.0]])
    history_old = np.zeros((2 * len(fir), frozen.N_RAW))
    history_old[:, : frozen.N_RAW - 2] = start.history[:, : frozen.N_RAW - 2]
    history_old[:, frozen.N_RAW - 2 :] = start.history[:, -2:]
    pos_old = np.array([start.history_pos], dtype=np.int64)
    out_old = np.empty((n, frozen.N_RAW))
    no_states = np.empty((0, frozen.N_STATE + frozen.N_PHASES))
    # the same step for both: the simulator's (chosen from the model, 2 per sample here)

    def run_frozen() -> np.ndarray:
        frozen.advance(
            y_old, phases_old, p_old, table, cos_off, sin_off, sim.time_step,
            sim.sampling.down, n, fir, history_old, pos_old, out_old, no_states,
            DISPLACEMENT_BOUND,
        )  # fmt: skip
        return out_old[:, :4].copy()

    run_frozen()  # compile / load both before timing
    sim.advance(n)
    sim.restore(start)
    y_old[:] = start.y
    phases_old[:3] = start.phases[named]
    pos_old[0] = start.history_pos

    old_times, new_times, deviation = [], [], 0.0
    for round_ in range(args.rounds):
        # alternate which goes first, so neither always meets a warm or cold cache
        order = ("frozen", "new") if round_ % 2 == 0 else ("new", "frozen")
        for which in order:
            t0 = time.process_time()
            for _ in range(args.chunks):
                if which == "frozen":
                    a_old = run_frozen()
                else:
                    # the kernel call alone, as for the frozen one (advance() adds
                    # the same tacho and copying work to either); it includes the
                    # divergence guard, which the frozen kernel does not have
                    a_new = sim._integrate(n, False)[0][:, :4].copy()
            elapsed = (time.process_time() - t0) / (args.chunks * 0.1)
            (old_times if which == "frozen" else new_times).append(elapsed)
        deviation = max(deviation, float(np.max(np.abs(a_new - a_old)) / np.max(np.abs(a_old))))
    old_ms, new_ms = 1e3 * min(old_times), 1e3 * min(new_times)
    print("paper default case, CPU ms per simulated second (best of "
          f"{args.rounds} rounds of {args.chunks} x 0.1 s, alternating):")  # fmt: skip
    print(f"  frozen hand-inlined kernel : {old_ms:7.2f}  (median "
          f"{1e3 * statistics.median(old_times):.2f})")  # fmt: skip
    print(f"  generated element kernel   : {new_ms:7.2f}  (median "
          f"{1e3 * statistics.median(new_times):.2f})")  # fmt: skip
    paired = [n / o for n, o in zip(new_times, old_times, strict=True)]
    print(f"  ratio generated / frozen   : {new_ms / old_ms:7.3f} of the best rounds, "
          f"{statistics.median(paired):.3f} median of the rounds paired (< 1: the new "
          "one is faster)")  # fmt: skip
    print(f"  max relative deviation of the accelerations: {deviation:.2e}")
    print(f"  generated kernel: {sim.kernel_path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
