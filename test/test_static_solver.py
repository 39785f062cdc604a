"""Issue 14 item 3: the static start without scipy (model/static_solver.py).

What must hold:
- the damped Newton iteration finds roots, says so only when the caller's test
  holds, and reports failure instead of returning a non-root as one;
- alone it finds the start of the realistic default, a 90 deg crack, 500 N m,
  the paper's ideal gearbox and 0.1 N m, the one the scipy root finders (and
  load steps, settling) find without it (the same positions to a picometre,
  both residuals below 1e-6 of the static mesh force), and a start it misses
  still reaches those fallbacks;
- a default ``simulate`` never imports scipy.optimize or scipy.special;
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from gearbox_sim_ros.model import GearboxConfig, GearboxSimulator
from gearbox_sim_ros.model import simulator as simulator_module
from gearbox_sim_ros.model.simulator import STATIC_RESIDUAL
from gearbox_sim_ros.model.static_solver import damped_newton, forward_jacobian


def test_forward_jacobian_of_a_linear_map_is_its_matrix():
    matrix = np.array([[3.0, -1.0, 0.5], [2.0, 4.0, 0.0], [0.0, 1.0, -7.0]])
    x = np.array([0.3, -2.0, 5.0])
    jacobian = forward_jacobian(lambda v: matrix @ v, x, matrix @ x)
    np.testing.assert_allclose(jacobian, matrix, rtol=1e-6, atol=1e-6)


def test_newton_finds_the_root_of_a_nonlinear_system():
    # x^3 + y = 1, y - x^2 = 0 (hardening, as a Hertzian contact): root near (0.7549, 0.5698)
    def residual(v: np.ndarray) -> np.ndarray:
        return np.array([v[0] ** 3 + v[1] - 1.0, v[1] - v[0] ** 2])

    x, converged = damped_newton(
        residual, np.array([5.0, -3.0]), lambda v: np.max(np.abs(residual(v))) < 1e-9
    )
    assert converged
    assert np.max(np.abs(residual(x))) < 1e-12  # polished past the acceptance test
    assert x[0] == pytest.approx(0.75487766624669276, abs=1e-12)


def test_newton_says_it_failed_where_there_is_no_root():
    # x^2 + 1 = 0 has no real root: the norm cannot fall below 1
    x, converged = damped_newton(
        lambda v: np.array([v[0] ** 2 + 1.0]), np.array([3.0]),
        lambda v: abs(v[0] ** 2 + 1.0) < 1e-6,
    )  # fmt: skip
    assert not converged
    assert abs(x[0]) < 3.0  # it still went downhill


def test_newton_stops_on_a_non_finite_residual():
    x, converged = damped_newton(lambda v: np.array([np.nan]), np.array([1.0]), lambda v: True)
    assert not converged
    assert x[0] == 1.0


def _free(sim: GearboxSimulator) -> np.ndarray:
    fixed = sim._fixed_rotation()
    return np.array([i for i in range(sim.description.layout.n_dof) if i != fixed])


def _failing_newton(residual, x0, accepted, reference_jacobian=None, max_iterations=50):
    return np.array(x0, dtype=np.float64), False


@pytest.mark.parametrize(
    "config",
    [
        GearboxConfig(),
        GearboxConfig().with_crack(angle_deg=90.0),
        GearboxConfig().with_operating(speed_rpm=1500.0, load_torque=500.0),
        # the two the reference Jacobian's steps are for: the linear start lies in the
        # bearings' clearance (ideal) or a mesh's backlash (0.1 N m), J is singular there
        GearboxConfig().paper_ideal(),
        GearboxConfig().with_operating(speed_rpm=1500.0, load_torque=0.1),
    ],
    ids=["default", "crack 90 deg", "500 N m", "ideal", "0.1 N m"],
)
def test_newton_start_is_the_scipy_start(config, monkeypatch):
    """Newton alone finds the start (no root finder, no load steps, no settling run),
    and it is the one the scipy chain finds without Newton, to a picometre."""
    methods = []
    solve = GearboxSimulator._solve_static

    def recording(self, start, free, method):
        methods.append(method)
        return solve(self, start, free, method)

    monkeypatch.setattr(GearboxSimulator, "_solve_static", recording)
    monkeypatch.setattr(GearboxSimulator, "_settle_at_rest", lambda *a: pytest.fail("settled"))
    sim = GearboxSimulator(config, warmup=0.0)
    assert methods == ["newton"]
    monkeypatch.undo()
    monkeypatch.setattr(simulator_module, "damped_newton", _failing_newton)
    scipy_sim = GearboxSimulator(config, warmup=0.0)
    tolerance = STATIC_RESIDUAL * sim._static_mesh_force()
    assert sim.static_residual(sim.static_state) < tolerance
    assert scipy_sim.static_residual(scipy_sim.static_state) < tolerance
    # the deflections are ~10-100 um: the same start to 1e-12 m
    np.testing.assert_allclose(sim.static_state, scipy_sim.static_state, rtol=0.0, atol=1e-12)


def test_a_start_newton_misses_falls_back_to_the_root_finders(monkeypatch):
    expected = GearboxSimulator(GearboxConfig(), warmup=0.0).static_state
    calls = []

    def failing(*args, **kwargs):
        calls.append(1)
        return _failing_newton(*args, **kwargs)

    monkeypatch.setattr(simulator_module, "damped_newton", failing)
    sim = GearboxSimulator(GearboxConfig(), warmup=0.0)
    assert len(calls) == 2  # from the linear model and from the nominal deflections
    assert sim.static_residual(sim.static_state) < STATIC_RESIDUAL * sim._static_mesh_force()
    np.testing.assert_allclose(sim.static_state, expected, rtol=0.0, atol=1e-12)


def test_default_simulate_imports_neither_scipy_optimize_nor_special(tmp_path):
    out = tmp_path / "run.npz"
    code = (
        "import sys\nfrom gearbox_sim_ros.cli import main\n"
        f"assert main(['simulate', '--duration', '0.05', '--out', {str(out)!r}]) == 0\n"
        "print(' '.join(sys.modules))"
    )
    loaded = set(
        subprocess.run(
            [sys.executable, "-c", code],
            check=True,
            capture_output=True,
            text=True,
            timeout=300,
        ).stdout.split()  # fmt: skip
    )
    assert out.exists()
    assert "gearbox_sim_ros.model.static_solver" in loaded  # the start ran
    assert "scipy.optimize" not in loaded
    assert "scipy.special" not in loaded


