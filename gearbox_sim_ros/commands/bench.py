"""``gearbox-sim bench``: speed figures of the model, measured side by side.

Prints (it asserts nothing; these machines are shared and noisy):

- real-time factor of the full model, one core, for every fault side by side
  with the healthy case in the same run (spall, crack, a bearing defect of
  each kind), and each one's cost: healthy over faulty real-time factor;
- a reference solution of the same equations by ``scipy.integrate.solve_ivp``
  (RK45, tight tolerances) over a short span: its real-time factor, the ratio,
  and how far our fixed-step states are from it;
- the time to rebuild the stiffness table for a new spall;
- first start (empty compile cache) and second start (cache warm), each in a
  fresh process: time from launch to the first simulated chunk.

``--convergence`` prints instead the convergence table of issue 14 item 1
(:mod:`..convergence`: the default step against a quarter of it on the TSA
residual, the envelope lines at the fault frequencies and the fault impulse
peak; ``--ideal`` on the paper's perfect gearbox).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from ..model import GearboxConfig, GearboxSimulator, MeshStiffness, SpallFault
from ..model.config import INTEGRATION_SCHEMES

PAPER_SPALL = SpallFault(length=2e-3, width=20e-3, depth=1e-3)
#: a bearing defect for the cost figures: 1 mm wide, 0.1 mm deep (m)
BEARING_DEFECT_SIZE = {"width": 1e-3, "depth": 0.1e-3}

_START_PROBE = (
    "import time; t0 = time.perf_counter()\n"
    "from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator\n"
    "sim = GearboxSimulator(GearboxConfig()); sim.advance(5120)\n"
    "print(time.perf_counter() - t0)\n"
)


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "bench", help="measure the model's speed (prints figures; not a test)"
    )
    parser.add_argument("--duration", type=float, default=5.0, help="simulated s per case")
    parser.add_argument("--reference-span", type=float, default=0.02, help="solve_ivp span (s)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.add_argument(
        "--convergence", action="store_true",
        help="print only the convergence table: the default step against a quarter of it "
             "on the TSA residual, envelope lines and fault impulse (issue 14)",
    )  # fmt: skip
    parser.add_argument("--convergence-duration", type=float, default=1.0,
                        help="simulated s per run of the convergence table")  # fmt: skip
    parser.add_argument("--radians-per-step", type=float, default=None,
                        help="accuracy target of the convergence table (default: the "
                             "configuration's)")  # fmt: skip
    parser.add_argument("--ideal", action="store_true",
                        help="the convergence table on the paper's perfect gearbox")
    parser.add_argument("--scheme", choices=INTEGRATION_SCHEMES, default=None,
                        help="the integration scheme (numerics.scheme) of every figure "
                             "(default: the configuration's)")  # fmt: skip
    parser.add_argument("--event-substeps", type=int, default=None,
                        help="sub-steps of a step in which a contact opens or closes "
                             "(numerics.event_substeps; 1: none; default: the "
                             "configuration's)")  # fmt: skip
    parser.set_defaults(func=run)


def _with_numerics(config: GearboxConfig, args: argparse.Namespace) -> GearboxConfig:
    """``config`` with the scheme and the event sub-steps asked for, if any."""
    asked = {"scheme": args.scheme, "event_substeps": args.event_substeps}
    return config.with_numerics(**{k: v for k, v in asked.items() if v is not None})


def real_time_factor(config: GearboxConfig, duration: float) -> float:
    """Simulated seconds per wall-clock second, in chunks of 0.1 s (best of 3)."""
    sim = GearboxSimulator(config)
    sim.advance(512)  # compiled code loaded, caches warm
    n = round(0.1 * sim.sample_rate)
    rates = []
    chunks = max(1, round(duration / 0.1 / 3))
    for _ in range(3):
        start = time.perf_counter()
        for _ in range(chunks):
            sim.advance(n)
        rates.append(chunks * 0.1 / (time.perf_counter() - start))
    return max(rates)


def reference_comparison(span: float) -> dict[str, float]:
    """Our RK4 against solve_ivp on the same right-hand side from the same state."""
    from scipy.integrate import solve_ivp

    sim = GearboxSimulator(GearboxConfig().with_spall(length=2e-3, width=20e-3, depth=1e-3))
    y0 = sim.state

    def fun(t: float, y: np.ndarray) -> np.ndarray:
        return sim.derivative(y, t)

    n_samples = max(1, round(span * sim.sample_rate))
    times = (np.arange(n_samples) + 1) / sim.sample_rate
    start = time.perf_counter()
    ref = solve_ivp(fun, (0.0, times[-1]), y0, method="RK45", t_eval=times, rtol=1e-9,
                    atol=1e-14, max_step=sim.time_step)  # fmt: skip
    ref_elapsed = time.perf_counter() - start
    start = time.perf_counter()
    ours = sim.advance(n_samples, record_states=True)
    ours_elapsed = time.perf_counter() - start
    # compare the transmission error, the quantity that drives everything
    geo = sim.geometry
    ca, sa = np.cos(sim.config.gears.pressure_angle), np.sin(sim.config.gears.pressure_angle)

    def te(q: np.ndarray) -> np.ndarray:
        return (
            (q[3] - q[0]) * ca + (q[1] - q[4]) * sa
            + geo.base_radius1 * q[2] + geo.base_radius2 * q[5]
        )  # fmt: skip

    te_ref = te(ref.y)
    te_ours = te(ours.states.T)
    deviation = float(np.max(np.abs(te_ours - te_ref)) / np.max(np.abs(te_ref)))
    return {
        "span_s": float(times[-1]),
        "solve_ivp_real_time_factor": float(times[-1] / ref_elapsed),
        "ours_real_time_factor": float(times[-1] / ours_elapsed),
        "speed_ratio": float(ref_elapsed / ours_elapsed),
        "max_relative_te_deviation": deviation,
    }


def stiffness_rebuild_ms(repeats: int = 20) -> dict[str, float]:
    """Time to rebuild the stiffness table for new spalls (healthy curve cached)."""
    model = MeshStiffness.from_config(GearboxConfig())
    model.table(None)
    times = []
    for i in range(repeats):
        spall = SpallFault(length=2e-3, width=(10 + i) * 1e-3, depth=1e-3, position=1.8e-3)
        start = time.perf_counter()
        model.table(spall)
        times.append((time.perf_counter() - start) * 1e3)
    # from the root circle up (the default reading of L): wholly below the pitch circle
    deep = SpallFault(length=2e-3, width=20e-3, depth=1e-3, position=0.0)
    start = time.perf_counter()
    model.table(deep)
    return {
        "median_ms": statistics.median(times),
        "max_ms": max(times),
        "below_pitch_ms": (time.perf_counter() - start) * 1e3,
    }


def start_times() -> dict[str, float]:
    """Launch-to-first-chunk in fresh processes: empty, then warm compile cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        figures = {}
        for key in ("first_start_s", "second_start_s"):
            start = time.perf_counter()
            probe = subprocess.run(
                [sys.executable, "-c", _START_PROBE], env=env, capture_output=True, text=True,
                check=True,
            )  # fmt: skip
            figures[key] = time.perf_counter() - start
            figures[key.replace("_s", "_in_process_s")] = float(probe.stdout.strip())
        return figures


def convergence(args: argparse.Namespace) -> int:
    from ..convergence import convergence_table, format_table, with_radians_per_step

    base = _with_numerics(GearboxConfig().paper_ideal() if args.ideal else GearboxConfig(), args)
    if args.radians_per_step is not None:
        base = with_radians_per_step(base, args.radians_per_step)
    rows, steps = convergence_table(base, args.convergence_duration)
    if args.json:
        print(json.dumps({"steps_s": steps, "rows": [vars(r) for r in rows]}, indent=2))
        return 0
    gearbox = "the paper's perfect gearbox" if args.ideal else "the realistic default"
    label = (f"{gearbox}, numerics.scheme = {base.numerics.scheme}, "
             f"numerics.radians_per_step = {base.numerics.radians_per_step:g}, "
             f"numerics.event_substeps = {base.numerics.event_substeps}, "
             f"{args.convergence_duration:g} s per run")  # fmt: skip
    print(format_table(rows, steps, label))
    return 0


def run(args: argparse.Namespace) -> int:
    if args.convergence:
        return convergence(args)
    base = _with_numerics(GearboxConfig(), args)
    figures: dict[str, object] = {}
    figures["real_time_factor"] = {
        "healthy": real_time_factor(base, args.duration),
        "spalled": real_time_factor(
            base.with_spall(length=2e-3, width=20e-3, depth=1e-3), args.duration
        ),  # fmt: skip
        "cracked": real_time_factor(base.with_crack(angle_deg=60.0), args.duration),
    }
    for kind in ("outer", "inner", "ball"):
        defect = base.with_bearing_defect(kind=kind, **BEARING_DEFECT_SIZE)
        figures["real_time_factor"][f"bearing {kind}"] = real_time_factor(defect, args.duration)
    healthy = figures["real_time_factor"]["healthy"]
    figures["fault_cost"] = {
        name: healthy / value for name, value in figures["real_time_factor"].items()
        if name != "healthy"
    }  # fmt: skip
    figures["reference"] = reference_comparison(args.reference_span)
    figures["stiffness_rebuild"] = stiffness_rebuild_ms()
    figures["start"] = start_times()
    if args.json:
        print(json.dumps(figures, indent=2))
        return 0
    rtf = figures["real_time_factor"]
    ref = figures["reference"]
    reb = figures["stiffness_rebuild"]
    st = figures["start"]
    print("gearbox-sim bench (one core; shared machine: figures vary run to run)")
    cost = figures["fault_cost"]
    for name, value in rtf.items():
        relative = f"  (cost {cost[name]:.2f}x the healthy run's)" if name in cost else ""
        print(f"  real-time factor, {name:13s}: {value:7.1f}x{relative}")
    print(
        f"  solve_ivp RK45 reference over {ref['span_s'] * 1e3:.0f} ms: "
        f"{ref['solve_ivp_real_time_factor']:.4f}x real time; "
        f"ours {ref['ours_real_time_factor']:.1f}x -> ratio {ref['speed_ratio']:.0f}x; "
        f"max TE deviation {ref['max_relative_te_deviation']:.2e}"
    )
    print(
        f"  stiffness table rebuild for a new spall: median {reb['median_ms']:.1f} ms, "
        f"max {reb['max_ms']:.1f} ms (spall below the pitch circle: {reb['below_pitch_ms']:.1f} ms)"
    )
    print(
        f"  start to first chunk: first start {st['first_start_s']:.2f} s (compiling), "
        f"second start {st['second_start_s']:.2f} s (cached)"
    )
    return 0
