"""pytest plugin (entry point ``pytest11``): a live simulator node for users' own tests.

Fixtures:

``gearbox_sim``
    Starts ``gearbox_sim_node`` on the test's ROS domain (``ROS_DOMAIN_ID``, or
    a random private one in 150..199, localhost discovery) with the parameters
    and scenario of the ``gearbox_sim`` marker, waits for its first chunk and
    yields a :class:`GearboxSim` handle; stops the node with SIGINT afterwards
    and fails the test if it did not exit cleanly::

        @pytest.mark.gearbox_sim(parameters={"noise_std": 0.02}, scenario="faults.yaml")
        def test_it(gearbox_sim): ...

``gearbox_evaluate``
    A function that runs a (small) suite against a detector command on the
    same kind of domain and returns the :class:`~.grading.SuiteGrades`; the
    scorecard goes to the test's ``tmp_path``.

Only pytest is imported at collection; rclpy when a fixture is used.
"""

from __future__ import annotations

import os
import random
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line(
        "markers",
        "gearbox_sim(parameters=None, scenario=None, start_timeout=60): configure the "
        "gearbox_sim fixture's node (node parameters; a scenario file or YAML text)",
    )


def _domain() -> int:
    os.environ.setdefault("ROS_DOMAIN_ID", str(random.randint(150, 199)))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
    os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    return int(os.environ["ROS_DOMAIN_ID"])


class GearboxSim:
    """A running simulator node and an rclpy node of the test's to talk to it.

    Parameters
    ----------
    parameters : node parameters (as in config/gearbox_sim_node.yaml).
    scenario : a scenario file path or YAML text (loaded at start, ``scenario_file``).
    workdir : where the parameter file, scenario and node log go.
    """

    def __init__(self, parameters: dict[str, Any] | None, scenario: str | Path | None,
                 workdir: Path, start_timeout: float = 60.0) -> None:  # fmt: skip
        import rclpy
        import yaml
        from diagnostic_msgs.msg import DiagnosticArray
        from gearbox_sim_msgs.msg import FaultState, SignalChunk
        from rclpy.executors import SingleThreadedExecutor

        from ..ros.qos import diagnostics_qos, latched_qos, stream_qos
        from .runner import _executable

        self.domain_id = _domain()
        self.env = dict(os.environ)
        self.workdir = workdir
        workdir.mkdir(parents=True, exist_ok=True)
        params = dict(parameters or {})
        if scenario is not None:
            path = Path(str(scenario))
            if "\n" in str(scenario) or not path.exists():
                path = workdir / "scenario.yaml"
                path.write_text(str(scenario))
            params["scenario_file"] = str(path.resolve())
            # the node reads files only inside allowed_directories
            allowed = list(params.get("allowed_directories", [".", "~/.ros/gearbox_sim"]))
            params["allowed_directories"] = [*allowed, str(path.resolve().parent)]
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain_id)
        self.node = rclpy.create_node(f"gearbox_sim_test_{os.getpid()}", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.fault_states: list[Any] = []
        self.chunks = 0
        self.sample_index = 0
        self._diagnostics: dict[str, Any] = {}
        self.node.create_subscription(SignalChunk, "/gearbox/accel", self._on_chunk,
                                      stream_qos(0.1))  # fmt: skip
        self.node.create_subscription(FaultState, "/gearbox/fault_state",
                                      self.fault_states.append, latched_qos())  # fmt: skip
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag,
                                      diagnostics_qos())  # fmt: skip
        params["wait_for_subscribers"] = 2  # accel and fault_state: this handle sees sample 0
        params_file = workdir / "gearbox_sim_node.yaml"
        params_file.write_text(yaml.safe_dump({"/**": {"ros__parameters": params}}))
        self._log = (workdir / "gearbox_sim_node.log").open("w")
        self.process = subprocess.Popen(
            [_executable("gearbox_sim_node"), "--ros-args", "--params-file", str(params_file)],
            env=self.env, stdout=self._log, stderr=subprocess.STDOUT,
        )  # fmt: skip
        self.spin(start_timeout, lambda: self.chunks > 0)
        if self.chunks == 0:
            self.stop()
            raise RuntimeError(f"gearbox_sim_node published nothing in {start_timeout:g} s: "
                               f"{self.log_text()[-2000:]}")  # fmt: skip

    # ------------------------------------------------------------ callbacks

    def _on_chunk(self, msg: Any) -> None:
        self.chunks += 1
        self.sample_rate = float(msg.sample_rate)
        self.sample_index = int(msg.first_sample_index) + int(msg.samples_per_channel)

    def _on_diag(self, msg: Any) -> None:
        for status in msg.status:
            level = status.level[0] if isinstance(status.level, bytes) else int(status.level)
            self._diagnostics[status.name] = {
                "level": level, "message": status.message,
                "values": {kv.key: kv.value for kv in status.values},
            }  # fmt: skip

    # ------------------------------------------------------------ the handle

    def spin(self, seconds: float, until: Callable[[], bool] | None = None) -> bool:
        """Process messages for up to ``seconds``, or until ``until()`` is true."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            if until is not None and until():
                return True
            if self.process.poll() is not None:
                raise RuntimeError(f"gearbox_sim_node exited with code {self.process.returncode}"
                                   f": {self.log_text()[-2000:]}")  # fmt: skip
            self.executor.spin_once(timeout_sec=0.02)
        return until() if until is not None else True

    @property
    def simulated_s(self) -> float:
        """Signal received so far (s)."""
        return self.sample_index / self.sample_rate if self.chunks else 0.0

    def _call(self, srv_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        client = self.node.create_client(srv_type, f"/gearbox_sim/{name}")
        try:
            if not client.wait_for_service(timeout_sec=timeout):
                raise TimeoutError(f"/gearbox_sim/{name} is not available")
            future = client.call_async(request)
            if not self.spin(timeout, future.done):
                raise TimeoutError(f"/gearbox_sim/{name} did not answer in {timeout:g} s")
            return future.result()
        finally:
            self.node.destroy_client(client)

    def set(self, **values: Any) -> None:
        """Set live parameters atomically (e.g. ``spall_width_mm=20.0``); raises if rejected."""
        from rcl_interfaces.msg import Parameter
        from rcl_interfaces.srv import DescribeParameters, SetParametersAtomically

        from ..ros.client import to_parameter_value

        names = list(values)
        described = self._call(DescribeParameters, "describe_parameters",
                               DescribeParameters.Request(names=names)).descriptors
        types = {n: d.type for n, d in zip(names, described, strict=False)}
        request = SetParametersAtomically.Request(parameters=[
            Parameter(name=n, value=to_parameter_value(v, types.get(n))) for n, v in values.items()
        ])  # fmt: skip
        result = self._call(SetParametersAtomically, "set_parameters_atomically", request).result
        if not result.successful:
            raise ValueError(f"rejected: {result.reason}")

    def wait_for_fault(self, predicate: Callable[[Any], bool] | str, timeout: float = 30.0) -> Any:
        """The first FaultState for which ``predicate`` holds (a str: in its label)."""
        test = (lambda s: predicate in s.label) if isinstance(predicate, str) else predicate
        found: list[Any] = []

        def done() -> bool:
            found[:] = [s for s in self.fault_states if test(s)][:1]
            return bool(found)

        if not self.spin(timeout, done):
            labels = sorted({s.label for s in self.fault_states})
            raise TimeoutError(f"no such fault state within {timeout:g} s (seen: {labels})")
        return found[0]

    def diagnostics(self, wait: float = 5.0) -> dict[str, Any]:
        """Fresh /diagnostics statuses by name: level (0 OK, 1 WARN, 2 ERROR), message, values.

        Waits (up to ``wait`` s) for the simulator's next status, so nothing is stale.
        """
        self._diagnostics.clear()
        self.spin(wait, lambda: any(n.startswith("gearbox_sim:") for n in self._diagnostics))
        return dict(self._diagnostics)

    def log_text(self) -> str:
        self._log.flush()
        return (self.workdir / "gearbox_sim_node.log").read_text()

    def stop(self) -> int:
        """SIGINT, wait; the exit code (0 = clean)."""
        if self.process.poll() is None:
            self.process.send_signal(2)
            try:
                self.process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.context.ok():
            self.executor.shutdown()
            self.node.destroy_node()
            self.context.try_shutdown()
        self._log.close()
        return self.process.returncode


@pytest.fixture
def gearbox_sim(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[GearboxSim]:
    """A running ``gearbox_sim_node`` (see the module docstring)."""
    marker = request.node.get_closest_marker("gearbox_sim")
    options = dict(marker.kwargs) if marker else {}
    handle = GearboxSim(
        options.get("parameters"), options.get("scenario"), tmp_path / "gearbox_sim",
        float(options.get("start_timeout", 60.0)),
    )  # fmt: skip
    try:
        yield handle
    finally:
        code = handle.stop()
    assert code == 0, f"gearbox_sim_node exited with code {code}: {handle.log_text()[-2000:]}"


@pytest.fixture
def gearbox_evaluate(tmp_path: Path) -> Callable[..., Any]:
    """``gearbox_evaluate(detector, alarm_topic, suite=None, preset=None, **options)`` -> grades.

    ``suite`` is a path or an already parsed mapping; ``options`` go to
    :func:`~gearbox_sim_ros.evaluate.api.evaluate_detector` (speed, threshold,
    status_name). Runs that failed raise, so a test never grades garbage.
    """

    def evaluate(detector: str | None, alarm_topic: str, suite: Any = None,
                 preset: str | None = None, **options: Any) -> Any:  # fmt: skip
        from .api import evaluate_detector
        from .suite import load_suite, parse_suite

        _domain()
        loaded = parse_suite(suite) if isinstance(suite, dict) else load_suite(suite, preset)
        result = evaluate_detector(loaded, alarm_topic, tmp_path / "scorecard", detector,
                                   **options)  # fmt: skip
        if result.errors:
            raise RuntimeError(f"runs failed: {result.errors}")
        return result.grades

    return evaluate
