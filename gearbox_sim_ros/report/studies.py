"""The paper's numerical studies, run with our model.

Every study is a list of :class:`StudyCase` (one simulation each). The cases are
independent, so :func:`run_cases` spreads them over processes; each worker
builds its own :class:`~gearbox_sim_ros.model.simulator.GearboxSimulator`,
runs it and returns a small :class:`CaseResult` (scalar indicators, plus the
few arrays the figures need), so little data crosses process boundaries.

Indicator definitions (the same for every case, fixed before looking at any
result):

- channel: ``sensor1_x``, the vertical acceleration of the resonator on the
  pinion-shaft housing (m/s^2), noise-free;
- vibration RMS: :func:`~gearbox_sim_ros.analysis.rms` of that channel;
- f_r1 envelope amplitude: amplitude at f_r1 of the spectrum of the (not
  squared) Hilbert envelope of the full-band signal, Hann window, read as the
  largest bin within one frequency resolution of f_r1 (m/s^2);
- GMF-band lines: amplitude spectrum (Hann), line at GMF + k f_r1 read the same
  way; SER sums the six sideband pairs (Hanna et al. 2011);
- stiffness RMS: RMS over one pinion revolution of the mesh stiffness table (N/m).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import math
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import analysis
from ..model import bearings
from ..model.config import ConfigError, FaultConfig, GearboxConfig, SpallFault, load_config
from ..model.simulator import GearboxSimulator, SimulationError, fault_response
from ..model.stiffness import (
    MeshStiffness,
    pinion_flank_length,
    spall_edge_lengths,
    spall_pocket,
)

#: the paper's spall (section III.E): sizes in m
PAPER_SPALL = {"length": 2e-3, "width": 20e-3, "depth": 1e-3, "position": 1.8e-3}
#: run length (s) of the error-free rig cases that read the rig's shaft lines apart
RIG_LINE_SECONDS = 8.0
#: crack angle of the paper's Fig 10 and of its experiment (deg)
PAPER_CRACK_DEG = 60.0
#: warm-up discarded before sample 0 (s): several time constants of the speed loop
WARMUP = 0.2
#: sidebands read around GMF (pairs)
N_SIDEBANDS = 6
#: span of the fault response (s), what Figs 9 and 10 show
RESPONSE_WINDOW = 0.2
CHANNEL = 0  # sensor1_x
#: the paper's test rig's motor speed (Table IV; physics.md section 11)
RIG_MOTOR_RPM = 1200.0


def rig_config_file() -> Path:
    """``config/test_rig.yaml``: the source tree's, else the installed share directory's."""
    source = Path(__file__).resolve().parents[2]
    for base in (source, Path(sys.prefix) / "share" / "gearbox_sim_ros"):
        candidate = base / "config" / "test_rig.yaml"
        if candidate.is_file():
            return candidate
    raise FileNotFoundError("config/test_rig.yaml not found (run scripts/setup.sh)")
CHANNEL_NAME = "sensor1_x"


@dataclass(frozen=True)
class StudyCase:
    """One simulation of the report: operating point and faults in SI units (sizes in
    m, angles in deg), reduced to indicators in a worker. Not a dataset case: a
    sweep's :class:`gearbox_sim_ros.recording.sweep.Case` is one recorded bag, its
    values live parameters in their own units (mm, rpm) with labels and a seed.

    ``keep`` names the arrays to return besides the indicators: ``"signal"``
    (accelerations and mesh channels), ``"balls"`` (ball loads of both
    bearings over ``ball_window`` s), ``"response"`` (the fault response over
    :data:`RESPONSE_WINDOW`: the faulty minus the healthy gearbox run from one
    and the same healthy steady state, so the difference is the fault's alone).
    """

    key: str
    duration: float
    speed_rpm: float = 1500.0
    load_nm: float = 20.0
    spall: tuple[tuple[str, float | str], ...] = ()
    crack_angle_deg: float = 0.0
    keep: tuple[str, ...] = ()
    ball_window: float = 0.25
    #: False: the paper's perfect gearbox, noise-free (what its claims are about);
    #: True: the realistic default, pitch errors and runout drawn from ``seed``
    #: (ISO 1328) and sensor noise seeded by it too
    realistic: bool = False
    seed: int = 0
    #: a model configuration file instead of the paper's gearbox (e.g. the test rig);
    #: ``speed_rpm`` is then its motor's speed
    config_file: str | None = None
    #: further faults, as (field of :class:`FaultConfig`, sorted (name, value) pairs),
    #: e.g. ``(("bearing", (("depth", 2e-4), ("kind", "outer"), ("width", 1e-3))),)``
    faults: tuple[tuple[str, tuple[tuple[str, float | int | str], ...]], ...] = ()

    def config(self) -> GearboxConfig:
        """The model configuration of this case (the paper's gearbox unless ``realistic``)."""
        base = load_config(self.config_file) if self.config_file else GearboxConfig()
        if self.realistic:
            base = base.with_manufacturing(seed=self.seed).replace(
                signal=dataclasses.replace(base.signal, seed=self.seed)
            )
        else:
            base = base.paper_ideal()
        config = base.with_operating(speed_rpm=self.speed_rpm, load_torque=self.load_nm)
        if self.spall:
            config = config.with_spall(**dict(self.spall))
        if self.crack_angle_deg > 0.0:
            config = config.with_crack(angle_deg=self.crack_angle_deg)
        if self.faults:
            fault = config.fault
            for name, values in self.faults:
                fault = dataclasses.replace(
                    fault, **{name: dataclasses.replace(getattr(fault, name), **dict(values))}
                )
            config = config.replace(fault=fault)
        return config

    @property
    def spall_mm(self) -> dict[str, float]:
        """The spall's sizes and position in mm (its text fields left out)."""
        return {k: v * 1e3 for k, v in self.spall if not isinstance(v, str)}


def spall_case(
    key: str, duration: float, crack_angle_deg: float = 0.0, **sizes: float
) -> StudyCase:
    """A case with the paper's spall, sizes in ``sizes`` (m) replacing its values."""
    spall = {**PAPER_SPALL, **sizes}
    return StudyCase(
        key, duration, spall=tuple(sorted(spall.items())), crack_angle_deg=crack_angle_deg
    )


@dataclass
class CaseResult:
    """Indicators (``metrics``, floats, units in :data:`METRIC_UNITS`) and kept arrays."""

    case: StudyCase
    metrics: dict[str, float]
    arrays: dict[str, np.ndarray] = field(default_factory=dict)
    seconds: float = 0.0


METRIC_UNITS = {
    "rms": "m/s^2",
    "rms_y": "m/s^2",
    "kurtosis": "-",
    "crest_factor": "-",
    "env_fr1": "m/s^2",
    "env_bpfo": "(m/s^2)^2",
    "env_bpfi": "(m/s^2)^2",
    "env_2bsf": "(m/s^2)^2",
    "env_2fr1": "m/s^2",
    "env_3fr1": "m/s^2",
    "env_fr2": "m/s^2",
    "gmf_amp": "m/s^2",
    "ser": "-",
    "stiffness_rms": "N/m",
    "stiffness_mean": "N/m",
    "stiffness_min": "N/m",
    "mesh_force_mean": "N",
    "mesh_force_max": "N",
    "mesh_force_min": "N",
}


def _line(freqs: np.ndarray, amp: np.ndarray, f: float, tol: float) -> float:
    return float(analysis.amplitude_at(freqs, amp, f, tol))


def signal_indicators(
    x: np.ndarray, fs: float, f_r1: float, gmf: float, f_r2: float | None = None
) -> dict[str, float]:
    """The indicators of the module docstring for one signal ``x`` (m/s^2) at ``fs`` (Hz);
    with ``f_r2`` (the studied gear's shaft rate, Hz) also its envelope line ``env_fr2``."""
    tol = fs / x.size  # one frequency bin
    fe, ae = analysis.envelope_spectrum(x, fs, band=None, squared=False)
    fa, aa = analysis.amplitude_spectrum(x, fs)
    out = {
        "rms": float(analysis.rms(x)),
        "kurtosis": float(analysis.kurtosis(x)),
        "crest_factor": float(analysis.crest_factor(x)),
        "env_fr1": _line(fe, ae, f_r1, tol),
        "env_2fr1": _line(fe, ae, 2.0 * f_r1, tol),
        "env_3fr1": _line(fe, ae, 3.0 * f_r1, tol),
        **({} if f_r2 is None else {"env_fr2": _line(fe, ae, f_r2, tol)}),
        "gmf_amp": _line(fa, aa, gmf, tol),
        "ser": float(
            analysis.sideband_energy_ratio(fa, aa, gmf, f_r1, n_sidebands=N_SIDEBANDS, tol_hz=tol)
        ),
    }
    for k in range(1, N_SIDEBANDS + 1):
        out[f"sb_plus{k}"] = _line(fa, aa, gmf + k * f_r1, tol)
        out[f"sb_minus{k}"] = _line(fa, aa, gmf - k * f_r1, tol)
    return out


def tsa_indicators(x: np.ndarray, fs: float, angle: np.ndarray, teeth: int) -> dict[str, float]:
    """Indicators of the pinion's time-synchronous average (Lebold et al. 2000):
    FM4 (difference-signal kurtosis), the residual's kurtosis and its variance
    and fourth central moment (from which NA4 against any reference variance
    follows: ``NA4 = m4 / var_ref^2``)."""
    tsa = analysis.time_synchronous_average(x, fs, shaft_angle=angle)
    if tsa.n_revolutions < 1:
        raise ValueError("the TSA needs at least one revolution")
    residual = analysis.residual_signal(tsa.average, teeth)
    centred = residual - residual.mean()
    return {
        "fm4": float(analysis.fm4(tsa.average, teeth)),
        "residual_kurtosis": float(analysis.kurtosis(residual)),
        "residual_var": float(np.mean(centred * centred)),
        "residual_m4": float(np.mean(centred**4)),
        "tsa_revolutions": float(tsa.n_revolutions),
    }


def bearing_lines(x: np.ndarray, fs: float, freqs: dict[str, float]) -> dict[str, float]:
    """The bearing-diagnostics lines of shaft 1's bearing (Randall & Antoni 2011): the
    squared envelope spectrum of the band the kurtogram picks (below 0.4 fs, the
    anti-alias pass band), read at BPFO, BPFI and 2 BSF (one bin; (m/s^2)^2)."""
    fe, ae = analysis.envelope_spectrum(x, fs, band="auto", squared=True,
                                        max_frequency=0.4 * fs)  # fmt: skip
    tol = fs / x.size
    return {
        "env_bpfo": _line(fe, ae, freqs["shaft1_bpfo"], tol),
        "env_bpfi": _line(fe, ae, freqs["shaft1_bpfi"], tol),
        "env_2bsf": _line(fe, ae, 2.0 * freqs["shaft1_bsf"], tol),
    }


def run_case(case: StudyCase) -> CaseResult:
    """Simulate one case and reduce it to indicators (runs in a worker process)."""
    start = time.perf_counter()
    config = case.config()
    try:
        sim = GearboxSimulator(config, warmup=WARMUP)
        chunk = sim.run(case.duration)
    except (ConfigError, SimulationError) as error:
        # a refused, failed or guarded run is an error of the report, never a data point
        raise type(error)(f"report case {case.key}: {error}") from error
    freqs = sim.characteristic_frequencies()
    fs = chunk.sample_rate
    x = chunk.accel[:, CHANNEL]
    metrics = signal_indicators(x, fs, freqs["f_r1"], freqs["gmf"], freqs["f_r2"])
    metrics["rms_y"] = float(analysis.rms(chunk.accel[:, 1]))
    if "tsa" in case.keep:
        metrics.update(tsa_indicators(x, fs, chunk.pinion_angle, config.gears.pinion.teeth))
    if "bearing_lines" in case.keep:
        metrics.update(bearing_lines(x, fs, freqs))
    table = sim.stiffness_table
    metrics.update(
        stiffness_rms=table.rms,
        stiffness_mean=table.mean,
        stiffness_min=table.min,
        mesh_force_mean=float(np.mean(chunk.mesh_force)),
        mesh_force_max=float(np.max(chunk.mesh_force)),
        mesh_force_min=float(np.min(chunk.mesh_force)),
        f_r1=freqs["f_r1"],
        gmf=freqs["gmf"],
        fs=fs,
    )
    arrays: dict[str, np.ndarray] = {}
    if "signal" in case.keep:
        arrays.update(
            accel=chunk.accel.astype(np.float32),
            mesh_force=chunk.mesh_force,
            mesh_stiffness=chunk.mesh_stiffness,
            pinion_angle=chunk.pinion_angle,
            tacho=chunk.tacho,
            table_angle=table.angle,
            table_stiffness=table.stiffness,
        )
    if "response" in case.keep:
        healthy_config = config.replace(fault=FaultConfig())
        base = GearboxSimulator(healthy_config, warmup=WARMUP)
        fault = config.fault
        before, after = fault_response(base, RESPONSE_WINDOW, spall=fault.spall, crack=fault.crack)
        arrays["response"] = after.accel[:, CHANNEL] - before.accel[:, CHANNEL]
    if "balls" in case.keep:
        # a second simulator: states are only needed over a short window
        sim_b = GearboxSimulator(config, warmup=WARMUP)
        part = sim_b.run(case.ball_window, record_states=True)
        cages = sim_b.cage_angles(part)
        # the pure Hertzian load K_b delta^1.5, as the paper plots it
        all_loads = sim_b.ball_loads(part, include_damping=False)
        for bearing in (1, 2):
            cage = cages[:, bearing - 1]
            loads = all_loads[:, bearing - 1]
            arrays[f"ball_loads{bearing}"] = loads
            arrays[f"ball_resultant{bearing}"] = bearings.resultant(loads, cage)
            arrays[f"cage_angle{bearing}"] = cage
        arrays["ball_time"] = np.arange(part.n_samples) / fs
        metrics["ftf1"] = freqs["shaft1_ftf"]
        metrics["ftf2"] = freqs["shaft2_ftf"]
    return CaseResult(case, metrics, arrays, time.perf_counter() - start)


def run_cases(
    cases: Sequence[StudyCase],
    workers: int = 2,
    progress: Callable[[CaseResult, int, int], None] | None = None,
) -> dict[str, CaseResult]:
    """Run ``cases`` on ``workers`` processes (1: in this process); results by key."""
    keys = [c.key for c in cases]
    if len(set(keys)) != len(keys):
        raise ValueError("case keys must be unique")
    results: dict[str, CaseResult] = {}
    if workers <= 1:
        for case in cases:
            results[case.key] = run_case(case)
            if progress:
                progress(results[case.key], len(results), len(cases))
        return results
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(run_case, c) for c in cases]
        for future in concurrent.futures.as_completed(futures):
            result = future.result()
            results[result.case.key] = result
            if progress:
                progress(result, len(results), len(cases))
    return results


# ------------------------------------------------------------------ the plan


@dataclass(frozen=True)
class StudyPlan:
    """Sweep values of every study (sizes in m, angles in deg) and the run length (s)."""

    duration: float
    lengths: tuple[float, ...]
    widths: tuple[float, ...]
    crack_angles: tuple[float, ...]
    grid_cracks: tuple[float, ...]
    grid_widths: tuple[float, ...]
    experiment_rpm: float = 1200.0 * 23.0 / 39.0  # paper Table IV: second shaft of the rig

    @classmethod
    def full(cls) -> StudyPlan:
        return cls(
            duration=2.0,
            lengths=tuple(np.round(np.arange(0.5, 3.01, 0.5) * 1e-3, 6)),
            widths=tuple(np.round(np.arange(5.0, 50.1, 5.0) * 1e-3, 6)),
            crack_angles=tuple(float(a) for a in range(0, 91, 10)),
            grid_cracks=(0.0, 30.0, 60.0, 90.0),
            grid_widths=(10e-3, 20e-3, 30e-3, 40e-3),
        )

    @classmethod
    def quick(cls) -> StudyPlan:
        return cls(
            duration=0.5,
            lengths=(1e-3, 3e-3),
            widths=(10e-3, 40e-3),
            crack_angles=(0.0, 30.0, 90.0),
            grid_cracks=(0.0, 60.0),
            grid_widths=(10e-3, 40e-3),
        )


def _length_key(v: float) -> str:
    return f"len{v * 1e3:.2f}"


def _width_key(v: float) -> str:
    return f"wid{v * 1e3:.1f}"


def build_cases(plan: StudyPlan) -> list[StudyCase]:
    """Every simulation of the report, without duplicates."""
    d = plan.duration
    cases = [
        StudyCase("healthy", d, keep=("signal", "balls")),
        dataclasses.replace(spall_case("spall", d), keep=("signal", "response")),
        StudyCase("crack", d, crack_angle_deg=PAPER_CRACK_DEG, keep=("signal", "response")),
    ]
    cases += [spall_case(_length_key(v), d, length=v) for v in plan.lengths]
    cases += [spall_case(_width_key(v), d, width=v) for v in plan.widths]
    cases += [StudyCase(f"crack{a:g}", d, crack_angle_deg=a) for a in plan.crack_angles if a > 0]
    cases += [
        spall_case(f"grid_c{a:g}_{_width_key(w)}", d, crack_angle_deg=a, width=w)
        for a in plan.grid_cracks
        for w in plan.grid_widths
    ]
    # the paper's test rig (Table IV), a real gearbox: the realistic default, seed 0
    rig = {"speed_rpm": RIG_MOTOR_RPM, "realistic": True, "config_file": str(rig_config_file())}
    # paper Table IV: 2 x 10 x 1 mm on the second pair's gear (53 teeth, shaft 3)
    exp_spall = {**PAPER_SPALL, "width": 10e-3, "gear": "gear"}
    cases += [
        StudyCase("rig_healthy", d, **rig),
        StudyCase("rig_crack", d, crack_angle_deg=PAPER_CRACK_DEG, **rig),
        StudyCase("rig_spall_gear", d, spall=tuple(sorted(exp_spall.items())), **rig),
    ]
    # the same rig without errors and noise, long enough (0.125 Hz bins) to part the
    # shaft-2 line (11.79 Hz) from the gear spall's 2 f_r3 (11.13 Hz)
    ideal_rig = {**rig, "realistic": False}
    cases += [
        StudyCase("rig_ideal_healthy", RIG_LINE_SECONDS, **ideal_rig),
        StudyCase("rig_ideal_spall_gear", RIG_LINE_SECONDS,
                  spall=tuple(sorted(exp_spall.items())), **ideal_rig),
    ]  # fmt: skip
    return cases


@dataclass
class Sweep:
    """One indicator table of a sweep: ``values`` (x axis, unit ``unit``) and results."""

    name: str
    variable: str
    unit: str
    values: np.ndarray
    results: list[CaseResult]

    def metric(self, name: str) -> np.ndarray:
        return np.array([r.metrics[name] for r in self.results])


def sweeps(plan: StudyPlan, results: dict[str, CaseResult]) -> dict[str, Sweep]:
    """Arrange the sweep results; the zero-size ends are the healthy case."""
    healthy = results["healthy"]
    length = [healthy] + [results[_length_key(v)] for v in plan.lengths]
    width = [healthy] + [results[_width_key(v)] for v in plan.widths]
    crack = [healthy if a == 0 else results[f"crack{a:g}"] for a in plan.crack_angles]
    if plan.crack_angles[0] != 0:
        crack = [healthy] + crack
    out = {
        "length": Sweep("length", "spall length", "mm",
                        np.array((0.0,) + plan.lengths) * 1e3, length),
        "width": Sweep("width", "spall width", "mm",
                       np.array((0.0,) + plan.widths) * 1e3, width),
        "crack": Sweep("crack", "crack angle", "deg",
                       np.array(sorted({0.0, *plan.crack_angles})), crack),
    }  # fmt: skip
    for a in plan.grid_cracks:
        row = [results[f"grid_c{a:g}_{_width_key(w)}"] for w in plan.grid_widths]
        out[f"grid_c{a:g}"] = Sweep(
            f"grid_c{a:g}", "spall width", "mm", np.array(plan.grid_widths) * 1e3, row
        )
    return out


# ---------------------------------------------------- investigation (no dynamics)


def compliance_budget(config: GearboxConfig, s: Iterable[float]) -> dict[str, np.ndarray]:
    """Each compliance of one tooth pair (m/N) at contact positions ``s`` (m), healthy
    and with ``config``'s spall; keys ``healthy:<name>`` and ``spalled:<name>``."""
    mesh = MeshStiffness.from_config(config)
    s = np.asarray(list(s), dtype=float)
    pocket = spall_pocket(mesh.geometry, config.fault.spall)
    out = {f"healthy:{k}": v for k, v in mesh.compliances(s).items()}
    out.update({f"spalled:{k}": v for k, v in mesh.compliances(s, pocket).items()})
    return out


def spall_location(config: GearboxConfig) -> dict[str, float]:
    """Where the spall sits on the pinion flank and in the mesh cycle (m, or fraction).

    ``r_low``/``r_high``: radii of the pocket edges as modelled (clipped to the
    tip); ``length_effective``: profile arc length inside the tooth; ``s_low``,
    ``s_high``: contact positions (roll length along the line of action) whose
    pinion contact radius lies on the pocket; ``single_low``/``single_high``:
    the single-pair zone; ``band_fraction``: share of the spalled tooth's contact
    period spent on the pocket; ``single_fraction``: share of that band in
    single-pair contact.
    """
    mesh = MeshStiffness.from_config(config)
    g = mesh.geometry
    pocket = spall_pocket(g, config.fault.spall)
    if pocket is None:
        raise ValueError("config has no active spall")
    rb = g.base_radius1

    def arc(r: float) -> float:  # involute arc length from the base circle
        return 0.5 * rb * ((r / rb) ** 2 - 1.0) if r >= rb else 0.0

    s_lo = max(float(g.pinion_roll_length(pocket.r_low)), g.s_start)
    s_hi = min(float(g.pinion_roll_length(pocket.r_high)), g.s_end)
    single_lo = g.s_start + (g.contact_ratio - 1.0) * g.base_pitch
    single_hi = g.s_start + g.base_pitch
    band = max(s_hi - s_lo, 0.0)
    overlap = max(min(s_hi, single_hi) - max(s_lo, single_lo), 0.0)
    return {
        "r_low": pocket.r_low,
        "r_high": pocket.r_high,
        "r_pitch": g.pitch_radius1,
        "r_tip": g.tip_radius1,
        "r_base": rb,
        "length_effective": arc(pocket.r_high) - arc(pocket.r_low)
        if pocket.r_low >= rb
        else float("nan"),
        "s_low": s_lo,
        "s_high": s_hi,
        "s_start": g.s_start,
        "s_end": g.s_end,
        "single_low": single_lo,
        "single_high": single_hi,
        "band_fraction": band / g.path_of_contact,
        "single_fraction": overlap / band if band > 0 else 0.0,
    }


def position_sensitivity(positions: Iterable[float]) -> dict[str, np.ndarray]:
    """Stiffness RMS change and deepest local drop against spall position (table only).

    The paper's spall (length, width, depth) at each ``position`` (m from the
    pitch circle to the rootward edge); returns arrays ``position`` (m),
    ``rms_change`` and ``max_drop`` (fractions, negative = lower than healthy).
    """
    base = GearboxConfig()
    mesh = MeshStiffness.from_config(base)
    healthy = mesh.table(None)
    pos = np.asarray(list(positions), dtype=float)
    rms_change, max_drop = [], []
    for p in pos:
        spall = base.with_spall(
            **{**PAPER_SPALL, "position": float(p), "position_reference": "pitch"}
        ).fault.spall
        t = mesh.table(spall)
        rms_change.append(t.rms / healthy.rms - 1.0)
        max_drop.append(float(np.min(t.stiffness / healthy.stiffness - 1.0)))
    return {"position": pos, "rms_change": np.array(rms_change), "max_drop": np.array(max_drop)}


def spall_readings() -> list[dict[str, object]]:
    """The paper's spall (2 x 20 x 1 mm at L = 1.8 mm) under each reading of L
    and each spall model: pocket radii (m) and the deepest drop of k_m in single
    and in double contact (fractions). Under ``pitch`` it runs past the tip: the
    row is the part on the tooth (cut at the tip, as before issue 10), marked
    ``cut``."""
    base = GearboxConfig()
    mesh = MeshStiffness.from_config(base)
    g = mesh.geometry
    healthy = mesh.table(None)
    single = healthy.pairs_in_contact == 1
    rows: list[dict[str, object]] = []
    for reference in ("root", "active_start", "pitch"):
        for model in ("slice", "section"):
            values = {**PAPER_SPALL, "position": 1.8e-3, "position_reference": reference,
                      "model": model}  # fmt: skip
            cut = False
            try:
                spall = base.with_spall(**values).fault.spall
            except ConfigError:
                room = (
                    pinion_flank_length(g)
                    - spall_edge_lengths(g, SpallFault(**{**values, "length": 1e-9}))[0]
                )
                spall = base.with_spall(**{**values, "length": room * (1 - 1e-9)}).fault.spall
                cut = True
            pocket = spall_pocket(g, spall)
            drop = 1.0 - mesh.table(spall).stiffness / healthy.stiffness
            rows.append({
                "reference": reference, "model": model, "cut": cut,
                "r_low": pocket.r_low, "r_high": pocket.r_high,
                "drop_single": float(drop[single].max()), "drop_double": float(drop[~single].max()),
            })  # fmt: skip
    return rows


def revolution_window(tacho: np.ndarray) -> slice:
    """Samples of the last complete pinion revolution (between two tacho pulses)."""
    pulses = np.flatnonzero(tacho > 0.5)
    if pulses.size < 2:
        raise ValueError("fewer than two tacho pulses: run longer than one revolution")
    return slice(int(pulses[-2]), int(pulses[-1]))


def mesh_force_in_window(result: CaseResult, lo: float, hi: float) -> dict[str, float]:
    """Max and mean mesh force (N) while the pinion angle is in ``[lo, hi)`` rad."""
    a = result.arrays
    angle = a["pinion_angle"]
    inside = (angle >= lo) & (angle < hi)
    f = a["mesh_force"][inside]
    return {"max": float(f.max()), "mean": float(f.mean()), "min": float(f.min())}


def tooth_window(config: GearboxConfig) -> tuple[float, float]:
    """Pinion angles (rad) where the spalled tooth's pocket is in contact."""
    loc = spall_location(config)
    rb = loc["r_base"]
    tooth = config.fault.spall.tooth
    z = config.gears.pinion.teeth
    offset = tooth * 2.0 * math.pi / z
    return (
        offset + (loc["s_low"] - loc["s_start"]) / rb,
        offset + (loc["s_high"] - loc["s_start"]) / rb,
    )
