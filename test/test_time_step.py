"""The integrator's step belongs to the model (issue 8 item 1, physics.md section 7)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from gearbox_sim_ros.model import ConfigError, GearboxConfig, GearboxSimulator, numerics
from gearbox_sim_ros.model.config import NumericsConfig, SupportConfig
from gearbox_sim_ros.model.drivetrain import describe_config
from gearbox_sim_ros.model.simulator import (
    design_decimation_filter,
    resampling_prototype_length,
)

PAPER_SPALL = {"length": 2e-3, "width": 20e-3, "depth": 1e-3}


def _at_rate(config: GearboxConfig, sample_rate: float) -> GearboxConfig:
    return config.replace(signal=dataclasses.replace(config.signal, sample_rate=sample_rate))


def _jacobian_modes(sim: GearboxSimulator) -> np.ndarray:
    """|lambda| of the simulator's own right-hand side, linearised at its state."""
    y0 = sim.state
    jac = np.empty((y0.size, y0.size))
    for i in range(y0.size):
        h = 1e-9 if i < y0.size // 2 else 1e-6
        up, down = y0.copy(), y0.copy()
        up[i] += h
        down[i] -= h
        jac[:, i] = (sim.derivative(up) - sim.derivative(down)) / (2 * h)
    return np.abs(np.linalg.eigvals(jac))


def test_default_step_is_the_one_the_model_always_used():
    sim = GearboxSimulator(GearboxConfig(), warmup=0.0)
    assert sim.steps_per_sample == 2
    assert sim.time_step == 1.0 / (2 * 51200.0)


def test_stiffest_mode_is_that_of_the_models_equations():
    """The step is chosen from the linearised element matrices; their largest
    |lambda| must be the model's own (its right-hand side's Jacobian), here the
    sensor resonators near 16.1 kHz."""
    sim = GearboxSimulator(GearboxConfig(), warmup=0.0)
    modes = _jacobian_modes(sim)
    estimate = numerics.stiffest_mode(sim.description)
    assert modes.max() / (2 * math.pi) == pytest.approx(16.1e3, rel=0.01)
    # conservative (bearings taken at the largest load) but by well under 1 %
    assert modes.max() <= estimate <= 1.01 * modes.max()
    assert estimate * sim.time_step <= sim.config.numerics.radians_per_step


MODEL_RATE = 102400.0  # the paper's gearbox at 1 rad per step: 4 x 25.6 kHz


@pytest.mark.parametrize("sample_rate", [1000.0, 2000.0, 5000.0, 10000.0, 44100.0, 1e6])
def test_every_accepted_sample_rate_gives_a_finite_signal(sample_rate):
    """Rates from the bottom to the top of the accepted range (1 kHz to 1 MHz):
    tied to the output rate, the step went NaN below ~12 kHz. Now every rate
    runs on the model's step, resampled by up/down."""
    sim = GearboxSimulator(_at_rate(GearboxConfig(), sample_rate), warmup=0.02)
    chunk = sim.run(0.03)
    assert np.all(np.isfinite(chunk.accel))
    assert np.all(np.isfinite(chunk.transmission_error))
    sampling = sim.sampling
    assert sim.time_step == 1.0 / MODEL_RATE
    assert sampling.model_rate * sampling.up / sampling.down == sample_rate
    assert math.gcd(sampling.up, sampling.down) == 1
    omega = numerics.stiffest_mode(sim.description)
    assert omega * sim.time_step <= 1.0
    # the lowest multiple of the quantum that meets the target: one fewer would not
    assert omega / (MODEL_RATE - numerics.MODEL_RATE_QUANTUM) > 1.0
    # RMS of what is in the pass band at 1 kHz (< 400 Hz) is small but real
    assert np.sqrt(np.mean(chunk.accel**2)) > 0.0


def test_a_rate_that_needs_too_many_steps_is_rejected_with_its_limit():
    """A very stiff sensor (1e12 N/m on 1 g: 5 MHz) at 1 kHz would need ~31 600
    steps per sample; the message names the lowest rate that works."""
    stiff = GearboxConfig(support=SupportConfig(resonator_stiffness=1e12, resonator_mass=1e-3))
    with pytest.raises(ConfigError) as error:
        GearboxSimulator(_at_rate(stiff, 1000.0))
    message = str(error.value)
    assert "signal.sample_rate = 1000.0 is out of range for this model: allowed >=" in message
    assert "\n" not in message
    lowest = float(message.split("allowed >= ")[1].split(" Hz")[0])
    model = describe_config(stiff)
    sampling = numerics.choose_sampling(_at_rate(stiff, lowest), model)
    assert sampling.steps_per_sample <= numerics.MAX_STEPS_PER_SAMPLE
    with pytest.raises(ConfigError):
        numerics.choose_sampling(_at_rate(stiff, lowest - 2.0), model)


def test_a_rate_without_a_small_ratio_to_the_model_rate_is_rejected_with_the_nearest():
    """30 000.5 Hz is 60001/204800 of the model's 102.4 kHz: a 5-million-tap
    filter. Refused in one line, naming two nearby whole rates, which work."""
    with pytest.raises(ConfigError) as error:
        GearboxSimulator(_at_rate(GearboxConfig(), 30000.5))
    message = str(error.value)
    assert message.startswith("signal.sample_rate = 30000.5 is out of range for this model")
    assert "(this one is 60001/204800)" in message and "\n" not in message
    nearest = message.split("nearest: ")[1].removesuffix(" Hz").split(", ")
    assert [float(n) for n in nearest] == [30000.0, 30001.0]
    model = describe_config(GearboxConfig())
    for rate in nearest:
        sampling = numerics.choose_sampling(_at_rate(GearboxConfig(), float(rate)), model)
        assert max(sampling.up, sampling.down) <= numerics.MAX_RESAMPLING_FACTOR


@pytest.mark.parametrize("sample_rate", [32000.0, 44100.0, 204800.0])
def test_the_output_is_the_model_rate_signal_resampled_by_scipy_upfirdn(sample_rate):
    """The kernel's polyphase resampler against scipy.signal.upfirdn applied to
    the same run published at the model's own rate (no filter): the same
    prototype, so they agree to the per-phase gain normalisation (~1e-5 of the
    signal). This pins the phase bookkeeping: one step or phase off would put
    the 16 kHz resonance out by a large fraction."""
    config = GearboxConfig().paper_ideal().with_spall(**PAPER_SPALL)
    raw = GearboxSimulator(_at_rate(config, MODEL_RATE), warmup=0.0).run(0.05).accel
    sim = GearboxSimulator(_at_rate(config, sample_rate), warmup=0.0)
    ours = sim.run(0.05).accel
    up, down = sim.sampling.up, sim.sampling.down
    length, _ = resampling_prototype_length(up, down)
    prototype = design_decimation_filter(max(up, down), length) * up
    # output m is taken after floor((m + 1) down / up) steps: one step later than
    # upfirdn's sample m, whose first input is the model's sample 0
    delayed = np.vstack([np.zeros((1, raw.shape[1])), raw])
    theirs = signal.upfirdn(prototype, delayed, up=up, down=down, axis=0)[1 : ours.shape[0] + 1]
    error = np.abs(ours - theirs).max(axis=0) / np.sqrt(np.mean(ours**2, axis=0))
    assert error.max() < 1e-4
    assert np.all(np.isfinite(ours))


def test_a_resampled_run_cut_into_chunks_equals_it_in_one_piece():
    """The resampling phase is state (SimulatorState.resampling_phase): 32 kHz in
    chunks of 7, 313 and 1000 samples, and through checkpoint and restore, bit
    for bit."""
    config = _at_rate(GearboxConfig(), 32000.0)
    whole = GearboxSimulator(config, warmup=0.01).advance(2640).accel
    sim = GearboxSimulator(config, warmup=0.01)
    pieces = [sim.advance(7).accel, sim.advance(313).accel]
    saved = sim.checkpoint()
    assert saved.resampling_phase == (320 * 16) % 5
    sim.advance(500)
    sim.restore(saved)
    pieces += [sim.advance(1000).accel, sim.advance(1320).accel]
    np.testing.assert_array_equal(np.vstack(pieces), whole)


def _band_powers(x: np.ndarray, fs: float, edges: np.ndarray) -> np.ndarray:
    # Hann segments overlapping by 3/4 weight every sample alike (the squared window
    # sums to a constant at that hop; at scipy's default 1/2 it swings between 0.5
    # and 1), so the estimate does not move when the spall's once-per-revolution
    # impulse shifts against the segments: the output's fixed filter delay differs
    # between rates (0.33 ms at 51.2 kHz, none at 102.4 kHz). 12.5 Hz bins: at 25 Hz
    # the realistic gearbox's shaft-rate line (runout) sat one bin from 0 Hz, where
    # its positive- and negative-frequency images overlap in the window's main lobe,
    # so the lowest band moved 1.4 % with the delay's phase; 2 bins away, 0.2 %.
    n = round(fs * 0.08)
    freqs, psd = signal.welch(x, fs=fs, nperseg=n, noverlap=3 * n // 4, axis=0)
    df = freqs[1] - freqs[0]
    bands = zip(edges[:-1], edges[1:], strict=True)
    return np.array([psd[(freqs >= lo) & (freqs < hi)].sum(axis=0) * df for lo, hi in bands])


def _without_noise(config: GearboxConfig) -> GearboxConfig:
    # sensor noise is drawn per output sample, so its spectrum depends on the rate
    # by design
    return config.replace(signal=dataclasses.replace(config.signal, noise_std=0.0))


GEARBOXES = {
    "paper's, spalled": GearboxConfig().paper_ideal().with_spall(**PAPER_SPALL),
    "realistic default": _without_noise(GearboxConfig()),
}


@pytest.fixture(scope="module", params=list(GEARBOXES))
def spectrum_at_51k2(request):
    config = GEARBOXES[request.param]
    return config, GearboxSimulator(config).run(0.4).accel


@pytest.mark.parametrize("sample_rate", [25600.0, 32000.0, 44100.0, 48000.0, 102400.0, 204800.0])
def test_spectrum_above_25k6_is_that_of_the_default_rate(spectrum_at_51k2, sample_rate):
    """Below 0.4 fs of both rates, every 400 Hz band of the four accelerometers
    within 90 dB of the total power is within 1 % of the 51.2 kHz run, on the
    paper's spalled gearbox and on the realistic default (all of whose bands
    are within 90 dB). Every rate runs on the model's step, so only the output
    filter differs; where no fractional decimation folds anything onto the weak
    bands (25.6, 102.4, 204.8 kHz), every band. (Before, the step changed with
    the rate, and bands 40-85 dB down moved by up to 27 %.) Below the 90 dB
    the 80 dB filter's own alias floor shows: bands of the paper's gearbox
    100 dB down move up to 2.1 % at 32 kHz, from the ~20 kHz content that
    folds onto them (0.2 % with a 100 dB filter; why it stays 80 dB:
    simulator.FIR_STOPBAND_DB)."""
    config, reference = spectrum_at_51k2
    sim = GearboxSimulator(_at_rate(config, sample_rate))
    assert sim.time_step == 1.0 / MODEL_RATE
    accel = sim.run(0.4).accel
    top = 0.4 * min(sample_rate, 51200.0)
    edges = np.arange(0.0, top + 1.0, 400.0)
    ours = _band_powers(accel, sample_rate, edges)
    ref = _band_powers(reference, 51200.0, edges)
    deviation = np.abs(ours / ref - 1.0)
    share = ref / ref.sum(axis=0)
    assert deviation[share >= 1e-9].max() < 0.01
    # every band, weak ones too, where no fractional decimation folds anything onto
    # them: an integer ratio (25.6 kHz: 1/4, as the test asked before) or no
    # decimation at all (102.4 kHz as is, 204.8 kHz interpolated)
    sampling = sim.sampling
    if sampling.up == 1 or sampling.up >= sampling.down:
        assert deviation.max() < 0.01
    assert np.abs(ours.sum(axis=0) / ref.sum(axis=0) - 1.0).max() < 0.01


def test_halving_the_accuracy_target_halves_the_step():
    config = GearboxConfig().replace(numerics=NumericsConfig(radians_per_step=0.5))
    sim = GearboxSimulator(config, warmup=0.0)
    assert sim.steps_per_sample == 4
    assert sim.time_step == 1.0 / (4 * 51200.0)


@pytest.mark.parametrize(
    "sample_rate, radians_per_step, scheme",
    [(51200.0, None, "rk4"), (51200.0, 0.3, "rk4"), (51200.0, None, "lawson"),
     (32000.0, None, "rk4"), (25600.0, None, "rk4"), (204800.0, None, "rk4")],
)  # fmt: skip
def test_filter_delay_is_the_delay_of_the_published_signal(
    sample_rate, radians_per_step, scheme
):
    """Output sample m shows the model at m / fs - filter_delay: measured on the
    pinion angle (the tacho's cosine and sine through the same filter as every
    channel) against the angle reached in the states, at constant speed. A whole
    number of samples, 13 at 51.2 kHz whatever the step, where the integrator
    decimates (with the shortest filter it was 27 steps by the simulator's account
    and 26 in fact at the default step, 387.5 at a sixteenth of it: a step off, and
    different between steps)."""
    config = _at_rate(GearboxConfig().with_numerics(scheme=scheme), sample_rate)
    if radians_per_step is not None:
        config = config.with_numerics(radians_per_step=radians_per_step)
    sim = GearboxSimulator(config, warmup=0.0)
    chunk = sim.run(0.1, record_states=True)
    fs = chunk.sample_rate
    up, down = sim.sampling.up, sim.sampling.down
    m = np.arange(chunk.n_samples)
    # sample m's state is the integrator's once it has taken floor((m + 1) down / up) steps
    state_time = ((m + 1) * down // up) * sim.time_step
    layout = sim.description.layout
    reached = np.unwrap(chunk.phases[:, 0] + chunk.states[:, layout.index("pinion", "rotation")])
    late = slice(200, None)  # past the filter's first fill
    shown = np.unwrap(chunk.pinion_angle[late])
    reached = reached[late]
    shown += 2 * math.pi * np.round((reached[0] - shown[0]) / (2 * math.pi))
    omega = (reached[-1] - reached[0]) / (state_time[-1] - state_time[200])
    delay = np.mean(reached - shown) / omega - np.mean(state_time[late] - m[late] / fs)
    assert delay == pytest.approx(sim.filter_delay, abs=0.02 * sim.time_step)
    if sim.sampling.up == 1:
        assert sim.filter_delay * fs == pytest.approx(round(sim.filter_delay * fs), abs=1e-9)
    if sample_rate == 51200.0:
        assert sim.filter_delay * fs == pytest.approx(13.0, abs=1e-9)
