"""The dashboard's ROS-free page computations: rings, decimation, marks."""

from __future__ import annotations

import numpy as np
import pytest

from gearbox_sim_ros.dashboard import views
from gearbox_sim_ros.model.config import GearboxConfig
from gearbox_sim_ros.model.geometry import characteristic_frequencies


def test_ring_keeps_the_newest_contiguous_samples_and_restarts_on_a_gap():
    ring = views.SampleRing(2, 10)
    block = np.arange(12, dtype=np.float32).reshape(2, 6)
    assert ring.push(0, block) is False  # the first push starts the ring
    assert ring.push(6, block + 100) is True
    assert ring.count == 10 and ring.end_index == 12
    np.testing.assert_array_equal(ring.latest(4)[0], [102, 103, 104, 105])
    # samples 4..7 of channel 1: 10, 11 of the first block, then 106, 107
    np.testing.assert_array_equal(ring.window(8, 4)[1], [10, 11, 106, 107])
    assert ring.window(13, 2) is None  # not received yet
    assert ring.window(4, 4) is None  # older than the ring holds
    assert ring.push(20, block) is False  # a gap: the old samples are not joined to it
    assert ring.count == 6 and ring.window(26, 7) is None


def test_min_max_columns_are_the_extremes_of_the_newest_groups():
    rng = np.random.default_rng(1)
    x = rng.normal(size=1003)
    lo, hi = views.min_max_columns(x, 100)
    groups = x[3:].reshape(100, 10)  # whole groups of the newest samples
    np.testing.assert_array_equal(lo, groups.min(axis=1).astype(np.float32))
    np.testing.assert_array_equal(hi, groups.max(axis=1).astype(np.float32))


def test_marks_follow_the_speed_in_effect():
    described = characteristic_frequencies(GearboxConfig())  # at 1500 rpm
    now = views.scaled_frequencies(described, 1200 / 60)
    assert now == pytest.approx(characteristic_frequencies(GearboxConfig(), speed_rpm=1200))
    marks = {m["label"]: m["hz"] for m in views.spectrum_marks(now, harmonics=2, sidebands=2)}
    assert marks == pytest.approx({
        "GMF": 500.0, "GMF-1f_r1": 480.0, "GMF+1f_r1": 520.0, "GMF-2f_r1": 460.0,
        "GMF+2f_r1": 540.0, "2xGMF": 1000.0, "2xGMF-1f_r1": 980.0, "2xGMF+1f_r1": 1020.0,
        "2xGMF-2f_r1": 960.0, "2xGMF+2f_r1": 1040.0,
    })  # fmt: skip
    env = {m["label"]: m["hz"] for m in views.envelope_marks(now)}
    assert env["f_r1"] == pytest.approx(20.0)
    assert env["BPFO"] == pytest.approx(now["shaft1_bpfo"]) and env["FTF"] < env["f_r2"]


def test_peak_bins_keep_a_line_at_its_height():
    freqs = np.arange(0, 1001, dtype=float)
    amp = np.zeros_like(freqs)
    amp[637] = 3.0
    df, out = views.peak_bins(freqs, amp, 900.0, 100)
    assert df == 10.0 and out.size == 91
    assert out.max() == 3.0 and int(np.argmax(out)) == 63
