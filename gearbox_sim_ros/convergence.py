"""Is the default step converged on what detectors look at? (issue 14 item 1)

For each case (healthy, the paper's spall, crack 60 deg, and a bearing
outer-race defect when the model has one) the same start is run at the
configured step and at a quarter of it (``numerics.radians_per_step / 4``),
and three figures are compared (physics.md section 7: convergence is shown on
the content monitoring uses, not on the RMS):

- the RMS of the residual of the synchronous average (TSA over the pinion's
  tacho, minus shaft orders 1-2 and the mesh harmonics; Lebold et al. 2000);
- the lines of the squared envelope at the case's fault frequencies (and
  twice them): f_r1 for the spall and the crack, BPFO of the defective
  bearing's shaft for the outer race; the healthy case has none;
- the peak of the fault impulse: max |faulty - healthy| from the same start
  (:func:`.model.simulator.fault_response`'s difference); healthy has none.

Each figure is taken on every accelerometer channel; the table gives the
largest relative deviation over the channels. It asserts nothing; the bench
prints it, and it reruns on whatever model is merged. Run it on the realistic
default (the baseline detectors meet: ISO 1328 errors, whose teeth lose
contact at 20 N m) and on the paper's perfect gearbox (``--ideal``); sensor
noise is off in both (it would be the same draws at both steps, but it is not
what converges). Cage slip is off: its random walk is tabulated over the
cage's angle, which the two steps reach slightly differently.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .analysis.indicators import rms
from .analysis.spectra import amplitude_at, envelope_spectrum
from .analysis.tsa import residual_signal, time_synchronous_average
from .model import GearboxConfig, GearboxSimulator
from .model.geometry import characteristic_frequencies
from .model.numerics import stiffest_mode

#: the acceptance of issue 14 item 1: every figure within this of the quarter step
TOLERANCE = 0.02


@dataclass(frozen=True)
class ConvergenceCase:
    """A fault to check: how to make it from a healthy configuration, and the
    names (keys of :func:`characteristic_frequencies`) of its fault frequencies."""

    name: str
    apply: Callable[[GearboxConfig], GearboxConfig] | None
    frequencies: tuple[str, ...]


def cases() -> list[ConvergenceCase]:
    """The cases of issue 14 item 1."""
    def spall(c: GearboxConfig) -> GearboxConfig:
        return c.with_spall(length=2e-3, width=20e-3, depth=1e-3)

    def outer(c: GearboxConfig) -> GearboxConfig:
        return c.with_bearing_defect(kind="outer", bearing=1, width=1e-3, depth=1e-4, slip=0.0)

    found = [
        ConvergenceCase("healthy", None, ()),
        ConvergenceCase("spall (paper)", spall, ("f_r1",)),
        ConvergenceCase("crack 60 deg", lambda c: c.with_crack(angle_deg=60.0), ("f_r1",)),
        ConvergenceCase("outer race (bearing 1)", outer, ("shaft1_bpfo",)),
    ]
    return found


def with_radians_per_step(config: GearboxConfig, radians_per_step: float) -> GearboxConfig:
    """``config`` at another accuracy target (its other numerics settings kept)."""
    return config.with_numerics(radians_per_step=radians_per_step)


def figures(config: GearboxConfig, case: ConvergenceCase, duration: float) -> dict[str, float]:
    """The case's figures at ``config``'s step, per channel, by name."""
    sim = GearboxSimulator(config)
    start = sim.checkpoint()
    healthy = sim.run(duration)
    fs = sim.sample_rate
    out: dict[str, float] = {}
    run = healthy
    if case.apply is not None:
        sim.restore(start)
        sim.reconfigure(case.apply(config))
        run = sim.run(duration)
    teeth = config.gears.pinion.teeth
    frequencies = characteristic_frequencies(sim.config)
    for k, channel in enumerate(("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y")):
        x = run.accel[:, k]
        tsa = time_synchronous_average(x, fs, tacho_signal=run.tacho)
        out[f"TSA residual RMS {channel}"] = float(rms(residual_signal(tsa.average, teeth)))
        if case.frequencies:
            freqs, amp = envelope_spectrum(x, fs)
            for name in case.frequencies:
                for harmonic in (1, 2):
                    f = harmonic * frequencies[name]
                    label = f"envelope {harmonic}x {name} {channel}"
                    out[label] = float(amplitude_at(freqs, amp, f, 1.0))
        if case.apply is not None:
            out[f"impulse peak {channel}"] = float(np.max(np.abs(x - healthy.accel[:, k])))
    return out


@dataclass
class Row:
    case: str
    figure: str  # the kind: "TSA residual RMS", "envelope ...", "impulse peak"
    deviation: float  # largest relative deviation over the channels
    channel: str  # where it is largest
    value: float  # that channel's value at the quarter step


def convergence_table(
    base: GearboxConfig | None = None, duration: float = 0.4
) -> tuple[list[Row], dict[str, float]]:
    """Rows of the convergence table and the steps compared (s); ``base`` without
    noise and cage slip (module docstring)."""
    base = base or GearboxConfig()
    base = base.replace(signal=dataclasses.replace(base.signal, noise_std=0.0))
    base = base.with_bearing_defect(slip=0.0)
    coarse_sim = GearboxSimulator(base, warmup=0.0)
    # the target that makes exactly 4 times the steps (the rounding to whole steps
    # per sample would otherwise give a step that is not a quarter)

    quarter = stiffest_mode(coarse_sim.description) * coarse_sim.time_step / 4.0
    fine_config = with_radians_per_step(base, quarter)
    fine_sim = GearboxSimulator(fine_config, warmup=0.0)

    if fine_sim.steps_per_sample != 4 * coarse_sim.steps_per_sample:
        raise RuntimeError("the reference run is not at a quarter of the step")
    steps = {"default": coarse_sim.time_step, "quarter": fine_sim.time_step}
    rows: list[Row] = []
    for case in cases():
        coarse = figures(base, case, duration)
        fine = figures(fine_config, case, duration)
        kinds: dict[str, list[tuple[float, str, float]]] = {}
        for label, reference in fine.items():
            kind, channel = label.rsplit(" ", 1)
            deviation = abs(coarse[label] / reference - 1.0)
            kinds.setdefault(kind, []).append((deviation, channel, reference))
        for kind, entries in kinds.items():
            deviation, channel, reference = max(entries)
            rows.append(Row(case.name, kind, deviation, channel, reference))
    return rows, steps


def format_table(rows: list[Row], steps: dict[str, float], label: str) -> str:
    lines = [
        f"convergence of {label}: step {steps['default'] * 1e6:.3g} us against a quarter "
        f"of it ({steps['quarter'] * 1e6:.3g} us); largest deviation over the 4 channels",
        f"  {'case':<24}{'figure':<30}{'deviation':>10}  {'channel':<10}{'value':>11}  ok",
    ]
    for r in rows:
        ok = "yes" if r.deviation <= TOLERANCE else "NO"
        lines.append(f"  {r.case:<24}{r.figure:<30}{100 * r.deviation:>9.2f}%  {r.channel:<10}"
                     f"{r.value:>11.4g}  {ok}")  # fmt: skip
    return "\n".join(lines)

