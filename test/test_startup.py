"""Issue 14, start quickly: lazy imports and the decimation filter without scipy.signal.

What must hold:
- a ``gearbox-sim`` subcommand imports only its own module, and a whole
  ``simulate`` run never imports ``scipy.signal`` (the most expensive import
  of a start);
- the decimation filter written out with numpy is scipy.signal's, bit for bit.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from scipy import signal

from gearbox_sim_ros.model.simulator import FIR_STOPBAND_DB, design_decimation_filter


def _modules_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", f"import sys\n{code}\nprint(' '.join(sys.modules))"],
        check=True, capture_output=True, text=True, timeout=300,
    ).stdout  # fmt: skip
    return set(out.split())


def test_a_subcommand_imports_only_its_own_module():
    loaded = _modules_after(
        "from gearbox_sim_ros.cli import build_parser\nbuild_parser('simulate')"
    )
    assert "gearbox_sim_ros.commands.simulate" in loaded
    assert "gearbox_sim_ros.commands.bench" not in loaded
    assert "gearbox_sim_ros.recording.bag_writer" not in loaded
    assert "scipy.signal" not in loaded


def test_simulate_never_imports_scipy_signal(tmp_path):
    out = tmp_path / "run.npz"
    loaded = _modules_after(
        "from gearbox_sim_ros.cli import main\n"
        f"assert main(['simulate', '--duration', '0.05', '--out', {str(out)!r}]) == 0"
    )
    assert out.exists()
    assert "numba" in loaded  # it did simulate
    assert "scipy.signal" not in loaded


@pytest.mark.parametrize("steps", [2, 3, 4, 5, 8, 16])
def test_decimation_filter_is_scipy_firwin_bit_for_bit(steps):
    # asked 3 dB above the stop band (Kaiser's formulas land ~1 dB short)
    n_taps, beta = signal.kaiserord(FIR_STOPBAND_DB + 3.0, 0.2 / (0.5 * steps))
    expected = signal.firwin(n_taps | 1, 0.5 / (0.5 * steps), window=("kaiser", beta))
    np.testing.assert_array_equal(design_decimation_filter(steps), expected)
