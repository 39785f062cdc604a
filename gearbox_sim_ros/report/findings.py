"""Our results against what the paper reports (physics.md section 8).

Each paper finding is split into claims; each claim gets a status from a rule
fixed here, before and independently of the numbers it is applied to:

- ``yes``: the claim holds, with an effect of at least :data:`NOTICEABLE`
  (1 %) of the healthy value (or the stated ratio);
- ``weak``: the direction is right but the effect is below that size, or only
  visible in a noise-free difference of two runs;
- ``no``: the claim does not hold.

Verdict of a finding: *agrees* if every claim is ``yes``, *disagrees* if every
claim is ``no``, *partly agrees* otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import signal as sps
from scipy import stats

from . import studies
from .atlas import THRESHOLD_SD
from .studies import CaseResult, StudyPlan, Sweep

#: smallest relative change we call an effect (fraction of the healthy value)
NOTICEABLE = 0.01
#: envelope f_r1 ratio faulty/healthy for "far above"
FAR_ABOVE = 10.0
#: Spearman rank correlation for "rises in general"
TREND = 0.5
#: max deviation from a straight line, as a fraction of the range, for "not linear"
NONLINEAR = 0.10
#: sideband lines that must at least double for "more sidebands" (of 12)
MORE_SIDEBANDS = 6

STATUS_TEXT = {
    "yes": "holds",
    "weak": "holds weakly",
    "no": "does not hold",
    "na": "not compared",
}


@dataclass
class Claim:
    """One checkable part of a paper finding, with our numbers."""

    text: str
    status: str
    numbers: str


@dataclass
class Finding:
    """A paper finding (physics.md section 8) compared with our results."""

    key: str
    figure: str
    paper: str
    claims: list[Claim]
    explanation: str = ""
    figures: list[str] = field(default_factory=list)
    fixed_verdict: str | None = None

    @property
    def verdict(self) -> str:
        if self.fixed_verdict is not None:
            return self.fixed_verdict
        statuses = {c.status for c in self.claims}
        if statuses == {"yes"}:
            return "agrees"
        if statuses == {"no"}:
            return "disagrees"
        return "partly agrees"


# ------------------------------------------------------------------ helpers


def _rel(a: float, b: float) -> float:
    return a / b - 1.0


def _pct(x: float) -> str:
    return f"{x * 100:+.3g} %"


def _magnitude_status(change: float, holds: bool) -> str:
    if not holds:
        return "no"
    return "yes" if abs(change) >= NOTICEABLE else "weak"


def _ratio_status(ratio: float) -> str:
    if ratio >= FAR_ABOVE:
        return "yes"
    return "weak" if ratio >= 2.0 else "no"


def rank_trend(x: np.ndarray, y: np.ndarray) -> float:
    """Spearman rank correlation of ``y`` with ``x`` (1: monotone rise)."""
    if np.ptp(y) == 0.0:
        return 0.0
    return float(stats.spearmanr(x, y).statistic)


def nonlinearity(x: np.ndarray, y: np.ndarray) -> float:
    """Largest deviation of ``y`` from its least-squares line, over the range of ``y``."""
    span = np.ptp(y)
    if span == 0.0:
        return 0.0
    fit = np.polyval(np.polyfit(x, y, 1), x)
    return float(np.max(np.abs(y - fit)) / span)


def _rise_claim(text: str, sweep: Sweep, metric: str, unit: str, ratio: bool = False) -> Claim:
    y = sweep.metric(metric)
    rho = rank_trend(sweep.values, y)
    change = _rel(y[-1], y[0])
    holds = rho >= TREND and y[-1] > y[0]
    if ratio:
        status = "no" if not holds else ("yes" if y[-1] / y[0] >= 2.0 else "weak")
        size = f"{y[-1] / y[0]:.3g}× the healthy value"
    else:
        status = _magnitude_status(change, holds)
        size = _pct(change)
    values = ", ".join(f"{v:g}: {m:.5g}" for v, m in zip(sweep.values, y, strict=True))
    return Claim(
        text, status,
        f"{sweep.variable} ({sweep.unit}) → {metric} ({unit}): {values}. Rank correlation "
        f"{rho:+.2f}; end vs healthy {size}.",
    )  # fmt: skip


def _fall_claim(text: str, sweep: Sweep) -> Claim:
    y = sweep.metric("stiffness_rms")
    steps = np.diff(y)
    change = _rel(y[-1], y[0])
    flat = int(np.sum(steps == 0.0))
    if np.any(steps > 0.0):
        status = "no"
    elif flat or abs(change) < NOTICEABLE:
        status = "weak"
    else:
        status = "yes"
    values = ", ".join(f"{v:g}: {m / 1e8:.6g}" for v, m in zip(sweep.values, y, strict=True))
    return Claim(
        text, status,
        f"{sweep.variable} ({sweep.unit}) → stiffness RMS (10^8 N/m): {values}. "
        f"Total {_pct(change)}"
        + (f"; {flat} step(s) with no change at all" if flat else "") + ".",
    )  # fmt: skip


def _sideband_claim(text: str, healthy: CaseResult, faulty: CaseResult) -> Claim:
    h, f = healthy.metrics, faulty.metrics
    names = [f"sb_{side}{k}" for side in ("minus", "plus") for k in range(1, 7)]
    doubled = [n for n in names if f[n] >= 2.0 * h[n]]
    largest = max(f[n] for n in names) / f["gmf_amp"]
    if not doubled:
        status = "no"
    elif len(doubled) >= MORE_SIDEBANDS and largest >= NOTICEABLE:
        status = "yes"
    else:
        status = "weak"

    def label(n: str) -> str:
        return ("GMF−" if "minus" in n else "GMF+") + n[-1] + "f_r1"

    return Claim(
        text, status,
        f"{len(doubled)} of 12 lines GMF ± k·f_r1 (k = 1..6) at least doubled "
        f"({', '.join(label(n) for n in doubled) or 'none'}); largest sideband "
        f"{largest * 100:.3g} % of the GMF line ({f['gmf_amp']:.3g} m/s²); SER "
        f"{h['ser']:.3g} → {f['ser']:.3g}.",
    )  # fmt: skip


@dataclass(frozen=True)
class Baseline:
    """The realistic healthy gearbox's envelope f_r1 line: mean and sd over ``seeds``
    gearboxes (ISO 1328 errors, sensor noise; the atlas's healthy runs of ``duration`` s)."""

    env_fr1_mean: float
    env_fr1_sd: float
    seeds: int
    duration: float

    def decibels(self, value: float) -> float:
        """``value`` (m/s², an amplitude) in dB re the baseline mean: 20 log10."""
        return 20.0 * math.log10(value / self.env_fr1_mean)


def _envelope_claim(
    text: str, healthy: CaseResult, faulty: CaseResult, baseline: Baseline | None = None
) -> Claim:
    a, b = healthy.metrics["env_fr1"], faulty.metrics["env_fr1"]
    # the paper's perfect gearbox has no f_r1 content: a ratio against it is a ratio
    # against numerical zero, so the line is quoted against the realistic baseline
    against = (
        f"{baseline.decibels(b):+.1f} dB re the realistic healthy gearbox's mean, "
        f"{baseline.env_fr1_mean:.3g} ± {baseline.env_fr1_sd:.2g} m/s² over {baseline.seeds} "
        f"seeds; " if baseline is not None else ""
    )
    return Claim(
        text, _ratio_status(b / a),
        f"envelope line at f_r1 {a:.3g} (perfect gearbox) → {b:.3g} m/s² ({against}"
        f"{b / faulty.metrics['rms'] * 100:.3g} % of the vibration RMS).",
    )  # fmt: skip


@dataclass(frozen=True)
class RealisticLine:
    """One fault's envelope f_r1 line on the realistic gearboxes of the atlas: the
    healthy mean and sd and the faulty mean over the same ``seeds`` gearboxes, whether
    that mean exceeds the healthy mean + :data:`.atlas.THRESHOLD_SD` sd (the atlas's
    verdict) and in how many of them the faulty value alone does."""

    healthy_mean: float
    healthy_sd: float
    faulty_mean: float
    detected: bool
    seeds_above: int
    seeds: int


def _realistic_claim(text: str, line: RealisticLine) -> Claim:
    """A fault line judged on real gearboxes (ISO 1328 errors and noise, one per seed),
    each faulty run against the healthy spread of the same gearboxes: ``yes`` when the
    faulty mean is at least :data:`FAR_ABOVE` times the healthy mean, ``weak`` when the
    atlas only detects it (mean above the healthy mean + its threshold), ``no`` otherwise."""
    threshold = line.healthy_mean + THRESHOLD_SD * line.healthy_sd
    ratio = line.faulty_mean / line.healthy_mean
    if ratio >= FAR_ABOVE:
        status = "yes"
    else:
        status = "weak" if line.detected else "no"
    return Claim(
        text, status,
        f"envelope line at f_r1 over {line.seeds} realistic gearboxes (ISO 1328 grade 6 errors, "
        f"sensor noise): healthy {line.healthy_mean:.3g} ± {line.healthy_sd:.2g} m/s², faulty "
        f"{line.faulty_mean:.3g} m/s² ({20.0 * math.log10(ratio):+.1f} dB; threshold mean + "
        f"{THRESHOLD_SD:g} sd = {threshold:.3g} m/s², exceeded in {line.seeds_above} of "
        f"{line.seeds} gearboxes).",
    )  # fmt: skip


def _realistic_why(line: RealisticLine) -> str:
    return (
        f" On a real gearbox the healthy envelope already carries an f_r1 line of "
        f"{line.healthy_mean:.3g} m/s² (mean of {line.seeds} gearboxes): each gear's pitch "
        "errors repeat once per revolution, and where the mesh deflection is below the "
        "grade's tooth-to-tooth pitch steps (at the paper's load: see the atlas) the pair "
        "loses contact at the early teeth and re-contacts with an impact; the fault's own line "
        f"({line.faulty_mean:.3g} m/s² with it) is "
        + ("far above that." if line.faulty_mean >= FAR_ABOVE * line.healthy_mean else
           "not far above it: the paper's claim holds for its perfect gearbox only.")
    )  # fmt: skip


def _regions(mask: np.ndarray) -> int:
    """Contiguous runs of True in a periodic boolean array."""
    if mask.all():
        return 1
    rises = np.sum(mask & ~np.roll(mask, 1))
    return int(rises)


# ------------------------------------------------------------------ findings


def fig7(healthy: CaseResult, spalled: CaseResult, budget_text: str, where_text: str) -> Finding:
    kh = healthy.arrays["table_stiffness"]
    ks = spalled.arrays["table_stiffness"]
    angle = np.degrees(healthy.arrays["table_angle"])
    lower = ks < kh * (1.0 - 1e-12)
    drop = float(np.min(ks / kh - 1.0))
    n_drops = _regions(lower)
    rms_change = _rel(spalled.metrics["stiffness_rms"], healthy.metrics["stiffness_rms"])
    at = int(np.argmin(ks / kh))
    stat = "no" if n_drops != 1 else ("yes" if -drop >= NOTICEABLE else "weak")
    a = Claim(
        "the stiffness drops once per pinion revolution", stat,
        f"{n_drops} region(s) per revolution below healthy, pinion angle "
        f"{angle[lower].min():.2f}–{angle[lower].max():.2f}°; deepest drop {_pct(drop)} "
        f"({kh[at] / 1e8:.4g} → {ks[at] / 1e8:.4g} ×10^8 N/m at {angle[at]:.2f}°); "
        f"stiffness RMS {_pct(rms_change)}.",
    )  # fmt: skip
    lo, hi = studies.tooth_window(spalled.case.config())
    loc = studies.spall_location(spalled.case.config())
    fh = studies.mesh_force_in_window(healthy, lo, hi)
    fsp = studies.mesh_force_in_window(spalled, lo, hi)
    change = _rel(fsp["max"], fh["max"])
    # the runs start identically, so their sample-by-sample difference is the spall's effect
    inside = (spalled.arrays["pinion_angle"] >= lo) & (spalled.arrays["pinion_angle"] < hi)
    diff = (spalled.arrays["mesh_force"] - healthy.arrays["mesh_force"])[inside]
    b = Claim(
        "the mesh force rises (while the spalled tooth is in contact)",
        _magnitude_status(change, change > 0.0),
        f"while the spall is in contact (pinion {math.degrees(lo):.2f}–{math.degrees(hi):.2f}°): "
        f"max {fh['max']:.1f} → {fsp['max']:.1f} N ({_pct(change)}), mean {fh['mean']:.2f} → "
        f"{fsp['mean']:.2f} N, spalled − healthy sample by sample {diff.min():+.1f} to "
        f"{diff.max():+.1f} N; over the run: max {healthy.metrics['mesh_force_max']:.1f} → "
        f"{spalled.metrics['mesh_force_max']:.1f} N, mean "
        f"{spalled.metrics['mesh_force_mean']:.1f} N "
        f"(static T/r_b1 = {spalled.case.load_nm / loc['r_base']:.1f} N).",
    )  # fmt: skip
    why = (
        f"{where_text} {budget_text} A lower stiffness under a transmitted load that does not "
        "change means a larger deflection, not a larger mean force: the spall only excites a "
        f"transient of {diff.min():+.1f} to {diff.max():+.1f} N in the mesh force (about 1 % of "
        "the mean), smaller than the healthy mesh dynamics, which already swing the force over "
        f"{healthy.metrics['mesh_force_min']:.0f}–{healthy.metrics['mesh_force_max']:.0f} N."
    )
    return Finding(
        "fig7", "Fig 7",
        "with a spall the stiffness drops once per pinion revolution; the mesh force rises.",
        [a, b], why, ["fig07_stiffness_mesh_force.png"],
    )  # fmt: skip


def load_passages(loads: np.ndarray, fs: float) -> list[tuple[float, int, float]]:
    """Complete passages of the balls through the load zone, in time order.

    A passage is a contiguous run of samples where a ball carries load, not cut by
    the ends of the record. Returns ``(centroid time (s), ball index, peak load
    (N))`` per passage; the load-weighted centroid is insensitive to the mesh
    ripple riding on the load.
    """
    out = []
    t = np.arange(loads.shape[0]) / fs
    for ball in range(loads.shape[1]):
        on = loads[:, ball] > 0.0
        edges = np.flatnonzero(np.diff(on.astype(np.int8)))
        starts = edges[~on[edges]] + 1  # off -> on
        ends = edges[on[edges]] + 1  # on -> off
        for a in starts:
            later = ends[ends > a]
            if later.size:
                seg = slice(a, later[0])
                w = loads[seg, ball]
                out.append((float(np.sum(w * t[seg]) / np.sum(w)), ball, float(w.max())))
    return sorted(out)


def fig8(healthy: CaseResult) -> Finding:
    a = healthy.arrays
    fs = healthy.metrics["fs"]
    claims = []
    for bearing in (1, 2):
        loads = a[f"ball_loads{bearing}"]
        loaded = (loads > 0.0).mean(axis=0)
        ftf = healthy.metrics[f"ftf{bearing}"]
        expected = 1.0 / (loads.shape[1] * ftf)
        passages = load_passages(loads, fs)
        times = np.array([p[0] for p in passages])
        order = np.array([p[1] for p in passages])
        gaps = np.diff(times)
        # the cage turns forward, so the ball behind (index - 1) is next into the zone
        successive = bool(order.size > 1 and np.all(np.diff(order) % loads.shape[1]
                                                    == loads.shape[1] - 1))  # fmt: skip
        in_turn = successive and bool(np.all(np.abs(gaps / expected - 1.0) < 0.05))
        rise_fall = bool(np.all((loaded > 0.05) & (loaded < 0.95)))
        claims.append(Claim(
            f"bearing {bearing}: each ball's load rises and falls, the balls in turn",
            "yes" if in_turn and rise_fall else "no",
            f"peak loads {loads.max(axis=0).min():.0f}–{loads.max(axis=0).max():.0f} N; each ball "
            f"carries load {loaded.min() * 100:.0f}–{loaded.max() * 100:.0f} % of the time; "
            f"{len(passages)} complete passages through the load zone, "
            f"{'each by the ball behind the previous one' if successive else 'NOT in ball order'}, "
            f"spaced {gaps.min() * 1e3:.2f}–{gaps.max() * 1e3:.2f} ms (1/(N_b·FTF) = "
            f"{expected * 1e3:.2f} ms); mean bearing reaction "
            f"{np.hypot(*a[f'ball_resultant{bearing}'].mean(axis=0)):.0f} N.",
        ))  # fmt: skip
    return Finding(
        "fig8", "Fig 8", "ball loads rise and fall in turn as balls pass the load zone.",
        claims, "", ["fig08_ball_loads.png"],
    )  # fmt: skip


def fig9(
    healthy: CaseResult, spalled: CaseResult, budget_text: str, baseline: Baseline | None = None,
    realistic: RealisticLine | None = None,
) -> Finding:
    fs, f_r1, gmf = spalled.metrics["fs"], spalled.metrics["f_r1"], spalled.metrics["gmf"]
    xh = healthy.arrays["accel"][:, studies.CHANNEL].astype(float)
    xs = spalled.arrays["accel"][:, studies.CHANNEL].astype(float)
    diff = spalled.arrays["response"]  # spalled - healthy from one state (studies.run_case)
    per_rev = int(round(fs / f_r1))
    peaks = [int(np.argmax(np.abs(diff[i * per_rev:(i + 1) * per_rev]))) + i * per_rev
             for i in range(diff.size // per_rev)]  # fmt: skip
    spacing = np.diff(peaks) / fs
    periodic = bool(spacing.size and abs(np.median(spacing) * f_r1 - 1.0) < 0.01)
    ratio_peak = np.max(np.abs(diff)) / np.max(np.abs(xh))
    a = Claim(
        "a spall gives impulses every 1/f_r1",
        "no" if not periodic else ("yes" if ratio_peak >= 0.10 else "weak"),
        f"the fault response (spalled − healthy, same start) peaks once per revolution, median "
        f"spacing {np.median(spacing) * 1e3:.2f} ms (1/f_r1 = {1e3 / f_r1:.0f} ms); its peak is "
        f"{ratio_peak * 100:.3g} % of the healthy signal's peak; kurtosis "
        f"{healthy.metrics['kurtosis']:.4g} → {spalled.metrics['kurtosis']:.4g}, crest factor "
        f"{healthy.metrics['crest_factor']:.4g} → {spalled.metrics['crest_factor']:.4g}.",
    )  # fmt: skip
    freqs, amp = _spectrum(xs, fs)
    top = _top_lines(freqs, amp, 5)
    harmonic = [abs(f / gmf - round(f / gmf)) * gmf < 2.0 * fs / xs.size and round(f / gmf) >= 1
                for f, _ in top]  # fmt: skip
    b = Claim(
        "the spectrum is dominated by GMF and its harmonics",
        "yes" if harmonic[0] and sum(harmonic) >= 3 else "no",
        "five largest lines: " + ", ".join(f"{f:.1f} Hz ({v:.3g} m/s²)" for f, v in top)
        + f"; {sum(harmonic)} of them at GMF harmonics.",
    )  # fmt: skip
    c = _sideband_claim("sidebands at GMF ± k·f_r1", healthy, spalled)
    d = _envelope_claim("the envelope f_r1 line is far above the healthy one (the paper's "
                        "perfect gearbox)", healthy, spalled, baseline)  # fmt: skip
    claims = [a, b, c, d]
    if realistic is not None:
        claims.append(_realistic_claim(
            "the envelope f_r1 line is far above the healthy one on a real gearbox", realistic
        ))  # fmt: skip
    names = _frequency_names(spalled)
    fz, az = freqs, amp
    zoom = (fz > gmf - 150.0) & (fz < gmf + 150.0) & (np.abs(fz - gmf) > 3.0 * fs / xs.size)
    sb = _top_lines(fz[zoom], az[zoom], 3)
    fe, ae = _envelope(xh, fs)
    env_top = _top_lines(fe[fe < 300.0], ae[fe < 300.0], 3)
    why = (
        "In both runs the strongest GMF sidebands are "
        + ", ".join(
            f"{f:.1f} Hz (GMF {f - gmf:+.1f} Hz{_name(f - gmf, names)}, {v:.3g} m/s²)"
            for f, v in sb
        )
        + " and the strongest healthy envelope lines "
        + ", ".join(f"{f:.1f} Hz{_name(f, names)} ({v:.3g} m/s²)" for f, v in env_top)
        + ": the bearings' varying compliance (balls passing the load zone) modulates the "
        "mesh far more than the spall does. "
        "The fault signature is there and has the paper's form (once per revolution, sidebands, "
        f"envelope line). What the spall does to the mesh (see Fig 7): {budget_text}"
        + (_realistic_why(realistic) if realistic is not None else "")
    )
    return Finding(
        "fig9", "Fig 9",
        "spall → impulses every 1/f_r1; spectrum dominated by GMF and its harmonics with "
        "sidebands at GMF ± k·f_r1; envelope spectrum f_r1 line far above the healthy one.",
        claims, why, ["fig09_spall_signals.png"],
    )  # fmt: skip


def _frequency_names(result: CaseResult) -> dict[str, float]:
    """Characteristic frequencies of a case's operating point (Hz), by short name."""
    from ..model.geometry import characteristic_frequencies

    f = characteristic_frequencies(result.case.config())
    return {
        "f_r1": f["f_r1"], "f_r2": f["f_r2"], "BPFO shaft 1": f["shaft1_bpfo"],
        "BPFO shaft 2": f["shaft2_bpfo"], "BPFI shaft 1": f["shaft1_bpfi"],
        "BPFI shaft 2": f["shaft2_bpfi"], "FTF shaft 1": f["shaft1_ftf"],
    }  # fmt: skip


def _name(f: float, names: dict[str, float], tol: float = 1.5) -> str:
    """' ≈ k × name' for the nearest multiple (k = 1..4) of a named frequency, else ''."""
    best = None
    for name, base in names.items():
        for k in range(1, 5):
            err = abs(abs(f) - k * base)
            if err <= tol and (best is None or err < best[0]):
                best = (err, name, k)
    if best is None:
        return ""
    return f" ≈ {'' if best[2] == 1 else f'{best[2]}×'}{best[1]}"


def _envelope(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    from .. import analysis

    return analysis.envelope_spectrum(x, fs, band=None, squared=False)


def _spectrum(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    from .. import analysis

    return analysis.amplitude_spectrum(x, fs)


def _top_lines(freqs: np.ndarray, amp: np.ndarray, n: int) -> list[tuple[float, float]]:
    """The ``n`` largest local maxima above 5 Hz, largest first."""
    keep = freqs > 5.0
    f, a = freqs[keep], amp[keep]
    idx, _ = sps.find_peaks(a)
    best = idx[np.argsort(a[idx])[::-1][:n]]
    return [(float(f[i]), float(a[i])) for i in best]


def fig10(
    healthy: CaseResult, cracked: CaseResult, baseline: Baseline | None = None,
    realistic: RealisticLine | None = None,
) -> Finding:
    a = _sideband_claim("a shaft crack gives more sidebands around GMF", healthy, cracked)
    b = _envelope_claim("the envelope f_r1 line goes up (the paper's perfect gearbox)", healthy,
                        cracked, baseline)  # fmt: skip
    claims = [a, b]
    if realistic is not None:
        claims.append(_realistic_claim("the envelope f_r1 line goes up on a real gearbox",
                                       realistic))  # fmt: skip
    why = (
        "In the model the breathing crack modulates the shaft-1 stiffness with f(φ) = "
        "[1 − cos(φ + θ + π)]/2 and adds the whirl e_w = R_w cos(ω1 t) to the transmission "
        "error, both a single harmonic of the shaft rotation: that raises the first sideband "
        "pair strongly and the higher pairs little, as a sinusoidal modulation does. The "
        "strongest sidebands stay those of the bearings (see Fig 9)."
        + (_realistic_why(realistic) if realistic is not None else "")
    )
    angle = cracked.case.crack_angle_deg
    return Finding(
        "fig10", "Fig 10",
        "shaft crack → more sidebands around GMF, envelope f_r1 line up "
        f"(here crack angle {angle:g}°).",
        claims, why, ["fig10_crack_signals.png"],
    )  # fmt: skip


def figs14_15(length: Sweep, width: Sweep, where_text: str, face_mm: float) -> Finding:
    claims = [
        _fall_claim("stiffness RMS falls as the spall length grows", length),
        _fall_claim("stiffness RMS falls as the spall width grows", width),
        _rise_claim("vibration RMS rises in general with length", length, "rms", "m/s²"),
        _rise_claim("vibration RMS rises in general with width", width, "rms", "m/s²"),
        _rise_claim(
            "f_r1 envelope line rises in general with length", length, "env_fr1", "m/s²", ratio=True
        ),  # fmt: skip
        _rise_claim(
            "f_r1 envelope line rises in general with width", width, "env_fr1", "m/s²", ratio=True
        ),  # fmt: skip
    ]
    nl = {name: nonlinearity(s.values, s.metric("env_fr1")) for name, s in
          (("length", length), ("width", width))}  # fmt: skip
    claims.append(Claim(
        "the rise is not linear",
        "yes" if min(nl.values()) >= NONLINEAR else ("weak" if max(nl.values()) >= NONLINEAR
                                                     else "no"),
        "largest deviation of the f_r1 line from a straight line: "
        + ", ".join(f"{k} {v * 100:.0f} % of its range" for k, v in nl.items()) + ".",
    ))  # fmt: skip
    below = width.values < face_mm - 1e-9
    rms_w = width.metric("rms")
    why = (
        f"{where_text} Spall lengths beyond that run off the tooth tip in the model, so the "
        "length sweep is flat from there on. The vibration RMS is set by the healthy mesh "
        f"vibration (GMF line {width.results[0].metrics['gmf_amp']:.3g} m/s²); below the full "
        f"face width it moves by {np.max(np.abs(rms_w[below] / rms_w[0] - 1.0)) * 100:.2g} % at "
        "most (and slightly down), only a "
        f"full-width spall ({face_mm:g} mm, contact lost over the band) raises it "
        f"({_pct(_rel(rms_w[-1], rms_w[0]))})."
    )
    return Finding(
        "figs14_15", "Figs 14–15",
        "stiffness RMS falls as spall length and width grow; vibration RMS and the f_r1 "
        "amplitude rise in general, not linearly.",
        claims, why, ["fig14_spall_length.png", "fig15_spall_width.png"],
    )  # fmt: skip


def fig16(crack: Sweep) -> Finding:
    a = _rise_claim("vibration RMS rises in general with the crack angle", crack, "rms", "m/s²")
    b = _rise_claim("f_r1 envelope line rises in general with the crack angle", crack,
                    "env_fr1", "m/s²", ratio=True)  # fmt: skip
    x = crack.values
    dips = []
    for metric in ("rms", "env_fr1"):
        y = crack.metric(metric)
        for i in range(1, y.size - 1):
            if y[i] < y[i - 1] and y[i] < y[i + 1]:
                dips.append((metric, x[i]))
    near = [d for d in dips if 20.0 <= d[1] <= 40.0]
    c = Claim(
        "a dip near 30°", "yes" if near else "no",
        "local minima: " + (", ".join(f"{m} at {v:g}°" for m, v in dips) or "none") + ".",
    )  # fmt: skip
    env1, env2 = crack.metric("env_fr1"), crack.metric("env_2fr1")
    top = int(np.argmax(env1))
    low = top + int(np.argmin(env1[top:]))
    after = (
        f", to {env1[low]:.3g} m/s² at {x[low]:g}°, and rises again to {env1[-1]:.3g} m/s² at "
        f"{x[-1]:g}°" if low < x.size - 1 else ""
    )  # fmt: skip
    why = (
        "The crack enters the model through the breathing stiffness loss ΔK (from I_c/I of the "
        "segment) and the whirl R_w, both growing smoothly with the crack depth a = R(1 − "
        "cos(β/2)); nothing in them is special at 30°. The f_r1 line peaks at "
        f"{x[top]:g}° ({env1[top]:.3g} m/s²) and falls beyond it{after}, while the 2·f_r1 "
        f"line grows up to {x[int(np.argmax(env2))]:g}° (2·f_r1: "
        + ", ".join(f"{v:g}°: {m:.3g}" for v, m in zip(x, env2, strict=True))
        + " m/s²): once the cracked shaft is soft enough, the GMF response over one revolution "
        "passes through an extremum as the crack opens and closes, so the envelope repeats "
        "twice per revolution and its energy moves from f_r1 to 2·f_r1. The vibration RMS, "
        "which does not care about that, rises almost monotonically."
    )
    return Finding(
        "fig16", "Fig 16",
        "crack angle 0°→90° in 10° steps: RMS and f_r1 amplitude rise in general (a dip near 30°).",
        [a, b, c], why, ["fig16_crack_angle.png"],
    )  # fmt: skip


def fig17(grid: dict[float, Sweep]) -> Finding:
    angles = sorted(grid)
    widths = grid[angles[0]].values
    rms = np.array([grid[a].metric("rms") for a in angles])  # (crack, width)
    env = np.array([grid[a].metric("env_fr1") for a in angles])
    rises = [rank_trend(np.array(angles), rms[:, j]) >= TREND for j in range(widths.size)]
    change = float(np.max(rms / rms[0:1, :] - 1.0))
    a = Claim(
        "RMS rises a little across the grid",
        "no" if not all(rises) else ("yes" if NOTICEABLE <= change <= 0.2 else "weak"),
        f"RMS rises with the crack angle at {sum(rises)} of {widths.size} widths; largest rise "
        f"over the no-crack row {_pct(change)}; range {rms.min():.4g}–{rms.max():.4g} m/s².",
    )  # fmt: skip

    def monotone(y: np.ndarray) -> bool:
        d = np.diff(y)
        return bool(np.all(d >= 0) or np.all(d <= 0))

    big_crack = [a for a in angles if a >= 60.0]
    wide = [j for j, w in enumerate(widths) if w >= 30.0]
    odd = [f"vs width at crack {a:g}°" for a in big_crack if not monotone(env[angles.index(a)])]
    odd += [f"vs crack at width {widths[j]:g} mm" for j in wide if not monotone(env[:, j])]
    table = "; ".join(
        f"crack {a:g}°: " + ", ".join(f"{v:.3g}" for v in env[i]) for i, a in enumerate(angles)
    )
    b = Claim(
        "the f_r1 line is no longer monotone for wide spalls and large cracks",
        "yes" if odd else "no",
        f"f_r1 line (m/s²) at widths {', '.join(f'{w:g}' for w in widths)} mm — {table}. "
        f"Not monotone: {', '.join(odd) or 'nowhere'}.",
    )  # fmt: skip
    spread = max(float(np.ptp(env[angles.index(a)]) / np.mean(env[angles.index(a)]))
                 for a in big_crack) if big_crack else float("nan")  # fmt: skip
    why = (
        f"Along the width axis, at cracks ≥ 60°, the f_r1 line varies by {spread * 100:.2g} % at "
        "most; the clear non-monotonicity is along the crack axis and is the crack's own "
        "(Fig 16: the line peaks near 60° and falls towards 80°). "
        "With a crack the f_r1 line is the crack's (tens of mm/s²), the spall's own line is "
        "one to two orders smaller, so the spall width shifts it only through the phase with "
        "which the two once-per-revolution responses add."
    )
    return Finding(
        "fig17", "Fig 17",
        "crack × spall grid: RMS rises a little; f_r1 amplitude no longer monotone for wide "
        "spalls and large cracks.",
        [a, b], why, ["fig17_crack_spall_grid.png"],
    )  # fmt: skip


#: a rig envelope line "rises" when it grows by at least this much (dB; 6 = doubled)
RIG_RISE_DB = 6.0
#: Table IV of the paper: the rig's characteristic frequencies (Hz)
TABLE_IV = {"shaft 1 (motor, 1200 rpm)": ("train_shaft1", 20.0),
            "shaft 2 (707.69 rpm)": ("train_shaft2", 11.79),
            "shaft 3": ("train_shaft3", 5.56),
            "GMF stage 1 (23/39)": ("train_stage1_gmf", 460.0),
            "GMF stage 2 (25/53)": ("gmf", 294.87)}  # fmt: skip


def _rig_line_claim(text: str, healthy: CaseResult, faulty: CaseResult, metric: str,
                    label: str) -> Claim:  # fmt: skip
    a, b = healthy.metrics[metric], faulty.metrics[metric]
    # "rises": by RIG_RISE_DB at least (a doubling), weakly if at all
    status = "yes" if b >= a * 10 ** (RIG_RISE_DB / 20) else ("weak" if b > a else "no")
    return Claim(
        text, status,
        f"{label}: {a:.3g} → {b:.3g} m/s² ({20.0 * math.log10(b / a):+.1f} dB re the healthy "
        "rig, the same realistic gearbox).",
    )  # fmt: skip


def experiment(results: dict[str, CaseResult], plan: StudyPlan) -> Finding:
    """Table IV and Fig 13 on the rig itself (config/test_rig.yaml, two stages)."""
    from ..model.geometry import GearPairGeometry, characteristic_frequencies
    from ..model.stiffness import spall_pocket

    h, c, s = results["rig_healthy"], results["rig_crack"], results["rig_spall_gear"]
    ih, i_s = results["rig_ideal_healthy"].metrics, results["rig_ideal_spall_gear"].metrics
    spalled = s.case.config()
    pocket = spall_pocket(GearPairGeometry.from_config(spalled.gears), spalled.fault.spall)
    pitch = GearPairGeometry.from_config(spalled.gears).pitch_radius2
    spall_db = max(abs(20.0 * math.log10(s.metrics[k] / h.metrics[k]))
                   for k in ("env_fr1", "env_2fr1", "env_3fr1", "env_fr2"))  # fmt: skip
    freqs = characteristic_frequencies(h.case.config())
    table = "; ".join(
        f"{name} {freqs[key]:.2f} Hz (paper {paper:g})" for name, (key, paper) in TABLE_IV.items()
    )
    exact = all(abs(freqs[key] - paper) <= 0.01 for key, paper in TABLE_IV.values())
    claims = [
        Claim("the rig's characteristic frequencies (Table IV)", "yes" if exact else "no", table),
        _rig_line_claim("crack 60°: the envelope line at the second shaft's f_r rises", h, c,
                        "env_fr1", f"line at f_r2 = {h.metrics['f_r1']:.2f} Hz"),
        _rig_line_claim("crack 60°: its harmonics rise (2 f_r)", h, c, "env_2fr1",
                        "line at 2 f_r2"),
        _rig_line_claim("crack 60°: its harmonics rise (3 f_r)", h, c, "env_3fr1",
                        "line at 3 f_r2"),
        _rig_line_claim("spall 2 × 10 × 1 mm on the second pair's gear: the envelope line at "
                        "the second shaft's f_r rises", h, s, "env_fr1",
                        f"line at f_r2 = {h.metrics['f_r1']:.2f} Hz"),
        _rig_line_claim("spall on the gear: its harmonics rise (2 f_r)", h, s, "env_2fr1",
                        "line at 2 f_r2"),
        _rig_line_claim("spall on the gear: its harmonics rise (3 f_r)", h, s, "env_3fr1",
                        "line at 3 f_r2"),
        # not the paper's: where the model puts a gear spall's impulses, once per turn
        # of the spalled gear
        _rig_line_claim("spall on the gear (not in the paper): the envelope line at the "
                        "spalled gear's own shaft rate (shaft 3) rises", h, s, "env_fr2",
                        f"line at f_r3 = {freqs['f_r2']:.2f} Hz"),
    ]  # fmt: skip
    return Finding(
        "experiment", "Table IV (experiment)",
        "two-stage rig (motor 1200 rpm; 23/39, then the studied 25/53 pair on the second "
        "shaft at 707.69 rpm), spall 2 × 10 × 1 mm on the second pair's gear, crack angle "
        "60°; Fig 13: the envelope lines of the second shaft's f_r and its harmonics rise "
        "with both faults.",
        claims,
        "Run on the rig itself (`config/test_rig.yaml`: the same elements, two stages on "
        "three shafts; values the paper does not give are chosen there), as a real gearbox: "
        f"the realistic default (ISO 1328 grade 6 errors, seed 0; sensor noise), {plan.duration:g} "
        "s per case, channel sensor1_x on the studied pinion's (shaft 2's) housing. The "
        "crack is on shaft 2, the studied pinion's shaft; the spall on tooth 0 of the 53-tooth "
        "gear on shaft 3 (`fault.spall.gear: gear`, L = 1.8 mm from its root circle: "
        f"r = {pocket.r_low * 1e3:.2f}–{pocket.r_high * 1e3:.2f} mm, its dedendum below the "
        f"{pitch * 1e3:.1f} mm pitch circle, met from the end of single contact on into "
        "double contact), so it meets the pinion once per turn of shaft 3, every 1/f_r3 = "
        f"{1.0 / freqs['f_r2']:.2f} s. On the rig without errors and noise "
        f"({studies.RIG_LINE_SECONDS:g} s, {1.0 / studies.RIG_LINE_SECONDS:g} Hz bins) the "
        f"spall takes the shaft-3 line from {ih['env_fr2']:.2g} to {i_s['env_fr2']:.2g} m/s² "
        f"and the second shaft's from {ih['env_fr1']:.3g} to {i_s['env_fr1']:.3g} m/s²: its "
        "impulses come once per gear turn, not once per turn of shaft 2, so the model puts "
        "a gear spall's lines at f_r3 and its harmonics, not at Fig 13's shaft-2 lines (in "
        "runs of 2 s or less the 2 f_r3 = 11.13 Hz line leaks into the reading at f_r2 = "
        "11.79 Hz: +21 dB there on the error-free rig at 2 s, measured when this was "
        "written). On the "
        "realistic rig the spall's f_r3 line is "
        f"1/{h.metrics['env_fr2'] / i_s['env_fr2']:.0f} of the healthy rig's own "
        f"({h.metrics['env_fr2']:.2g} m/s², from the drawn errors of the gears), so it does "
        "not stand out at the paper's 20 N m: none of the four spall lines moves by more than "
        f"{spall_db:.2f} dB (a \"holds weakly\" there is the rule's any rise, not a line "
        "standing out). The paper gives no measured values, "
        "only the qualitative Fig 13. The healthy rig's envelope already has a shaft-2 line "
        "(the two meshes on shaft 2 beat at its rate, and its gears' drawn errors add to it); "
        "the drawn pitch errors and runout of every gear give the shaft 1 and shaft 3 lines.",
        [],
    )  # fmt: skip
