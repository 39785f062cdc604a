"""Issue 14, start quickly: lazy imports and the decimation filter without scipy.signal.

What must hold:
- a ``gearbox-sim`` subcommand imports only its own module, and a whole
  ``simulate`` run never imports ``scipy.signal`` (the most expensive import
  of a start), nor ``scipy.linalg`` (numba's BLAS check, model/numba_start.py),
  and scipy.linalg and numba's BLAS calls work as ever after it;
- the decimation filter written out with numpy is scipy.signal's, bit for bit;
- `gearbox-sim simulate` fills the whole run while the kernel runs, with the samples
  of `GearboxSimulator.run` bit for bit, and a failure there reaches the caller.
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
    assert "numba.np.arraymath" in loaded  # numba's registries are loaded ...
    assert "scipy.linalg" not in loaded  # ... without scipy.linalg's package init


def test_scipy_linalg_and_blas_work_after_the_quick_registries():
    """After a simulator start (numba's registries loaded without scipy.linalg), a
    later ``import scipy.linalg`` is whole (its cython_blas attribute included) and a
    jitted function calling BLAS compiles and gives numpy's answer."""
    code = (
        "import numpy as np, numba\n"
        "from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator\n"
        "GearboxSimulator(GearboxConfig()).advance(64)\n"
        "assert 'scipy.linalg' not in sys.modules\n"
        "import scipy.linalg\n"
        "assert scipy.linalg.cython_blas is sys.modules['scipy.linalg.cython_blas']\n"
        "a = np.arange(9.0).reshape(3, 3)\n"
        "np.testing.assert_allclose(scipy.linalg.solve(a + 3 * np.eye(3), np.ones(3)),"
        " np.linalg.solve(a + 3 * np.eye(3), np.ones(3)))\n"
        "matmul = numba.njit(lambda x, y: x @ y)\n"
        "np.testing.assert_array_equal(matmul(a, a), a @ a)"
    )
    assert "numba" in _modules_after(code)


def test_without_the_blas_extension_numba_imports_scipy_linalg_itself():
    """Where scipy's BLAS extension cannot be found, load_numba_registries falls back
    to numba's own import, which loads the whole scipy.linalg: slower, never broken."""
    code = (
        "from gearbox_sim_ros.model import numba_start\n"
        "numba_start._blas_extension_spec = lambda: None\n"
        "numba_start.load_numba_registries()\n"
        "assert 'numba.np.arraymath' in sys.modules and 'scipy.linalg' in sys.modules"
    )
    assert "numba.np.arraymath" in _modules_after(code)


@pytest.mark.parametrize("steps", [2, 3, 4, 5, 8, 16])
def test_decimation_filter_is_scipy_firwin(steps):
    """The same design as scipy.signal.firwin (length, window, cutoff): equal to
    the last bits (numpy's I0 rounds its exp differently from scipy's at a few
    percent of the points; a wrong length, beta or cutoff would be off by far more)."""
    # asked 3 dB above the stop band (Kaiser's formulas land ~1 dB short)
    n_taps, beta = signal.kaiserord(FIR_STOPBAND_DB + 3.0, 0.2 / (0.5 * steps))
    expected = signal.firwin(n_taps | 1, 0.5 / (0.5 * steps), window=("kaiser", beta))
    ours = design_decimation_filter(steps)
    assert ours.shape == expected.shape
    last_bits = 4 * np.finfo(float).eps * expected.max()
    np.testing.assert_allclose(ours, expected, rtol=0, atol=last_bits)


@pytest.mark.parametrize("duration, chunk_samples", [(0.05, 51200), (0.3, 5000), (0.2, 2048)])
def test_simulate_run_whole_is_sim_run_bit_for_bit(duration, chunk_samples):
    """The simulate command's run (chunks copied into the whole arrays by a second
    thread) holds exactly the samples of ``GearboxSimulator.run``, noise included."""
    from gearbox_sim_ros.commands.simulate import RUN_FIELDS, run_whole
    from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator

    config = GearboxConfig().with_spall(length=2e-3, width=20e-3, depth=1e-3)
    ours = run_whole(GearboxSimulator(config), duration, chunk_samples=chunk_samples)
    reference = GearboxSimulator(config).run(duration, chunk_samples=chunk_samples)
    assert ours.n_samples == reference.n_samples == round(duration * 51200)
    assert ours.first_sample_index == reference.first_sample_index
    for name in RUN_FIELDS:
        np.testing.assert_array_equal(getattr(ours, name), getattr(reference, name), name)


def test_simulate_run_whole_raises_what_the_copy_raised():
    """A failure in the copying thread is not lost: the run stops and raises it."""
    import dataclasses

    from gearbox_sim_ros.commands.simulate import run_whole
    from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator

    sim = GearboxSimulator(GearboxConfig())
    advance = sim.advance
    calls = []

    def misplaced(n_samples):  # the third chunk claims a place past the run's end
        calls.append(n_samples)
        chunk = advance(n_samples)
        return dataclasses.replace(chunk, first_sample_index=10**9) if len(calls) == 3 else chunk

    sim.advance = misplaced
    with pytest.raises(ValueError, match="broadcast"):
        run_whole(sim, 0.5, chunk_samples=1024)
    assert len(calls) < 12  # it stopped soon after (the queue holds 4), not after all 25


def test_warm_cache_leaves_the_start_compiled(tmp_path):
    """After ``model.warm_cache`` (what scripts/setup.sh runs) a start in a new
    process loads every kernel function it calls from the cache: no compiling in
    the first start after installing."""
    import json
    import os

    env = dict(os.environ)
    env["GEARBOX_SIM_CACHE_DIR"] = str(tmp_path)
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")
    subprocess.run(
        [sys.executable, "-m", "gearbox_sim_ros.model.warm_cache"],
        env=env, check=True, capture_output=True, timeout=600,
    )  # fmt: skip
    code = (
        "import json\n"
        "from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator\n"
        "sim = GearboxSimulator(GearboxConfig())\n"
        "sim.advance(100)\n"
        "module = sim._kernel.module\n"
        "print(json.dumps({name: [sum(f.stats.cache_hits.values()),"
        " sum(f.stats.cache_misses.values())] for name in ('rhs', 'advance')"
        " for f in [getattr(module, name)]}))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, check=True, capture_output=True, text=True,
        timeout=600,
    ).stdout  # fmt: skip
    counts = json.loads(out.strip().splitlines()[-1])
    assert counts == {name: [1, 0] for name in ("rhs", "advance")}, counts  # the jitted ones
