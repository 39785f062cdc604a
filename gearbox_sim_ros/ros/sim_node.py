"""The ``gearbox_sim`` node: the simulation session as a live ROS 2 sensor.

The node only wires things together; what to publish comes from
:class:`gearbox_sim_ros.session.SimulationSession`, pacing from
:mod:`gearbox_sim_ros.pacing`, parameter tables from :mod:`.parameters`.

Threads, and why: the session advances in a dedicated thread that simulates a
chunk (~7 ms for 0.1 s of data), sleeps until the chunk's absolute deadline and
publishes it. The executor (single-threaded, main thread) serves parameters
and services meanwhile. A timer callback on the executor would share its queue
with service calls (loading a scenario file, opening a bag) and so be delayed
by them, and rclpy timers re-arm from when they ran, not from an absolute
schedule. The two threads share the session under one lock, held only for a
chunk's step (a few ms) or a request, so neither blocks the other for long.

Live changes go through :meth:`SimulationSession.request`, which validates and
queues them for the next chunk not yet simulated (the thread simulates one
chunk ahead of its deadline, so a change shows up 1-2 chunks after the set).

Recording (``record`` / ``~/start_recording``): every message the node
publishes is also serialized and written by the same thread right after it is
published, so a bag holds exactly the published stream; the description and
fault state come first in every bag. A write error ends the recording (error
log, diagnostics) and the node goes on simulating and publishing.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
import traceback
from collections.abc import Sequence
from contextlib import AbstractContextManager
from datetime import datetime
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from gearbox_sim_msgs.srv import LoadScenario, StartRecording
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

from .. import __version__
from ..frames import TOPIC_TF_STATIC, namespace_frame_prefix
from ..model.config import ConfigError, load_config
from ..model.profiles import parse_profile
from ..model.simulator import DivergenceError, GearboxSimulator
from ..pacing import PublishStats, Schedule
from ..scenario import LIVE_PARAMETERS, Scenario, apply_live_values, load_scenario
from ..session import SessionOptions, SimulationSession
from ..stream import (
    FAULT_STATE,
    GEARBOX_DESCRIPTION,
    OPERATING_POINT,
    SIGNAL_CHUNK,
    TOPIC_ACCEL,
    TOPIC_DESCRIPTION,
    TOPIC_FAULT,
    TOPIC_MESH,
    TOPIC_OPERATING,
    TOPIC_TACHO,
    Publication,
)
from ..summaries import CHANNEL_STATS, SIGNAL_PREVIEW, TOPIC_PREVIEW, TOPIC_STATS
from .allowed_paths import AllowedDirectories
from .convert import message_class, time_from_ns, to_message
from .diagnostics import NODE_NAME, SimulationStatus, diagnostic_array
from .live_recording import LiveRecording
from .parameters import (
    changed_live_values,
    config_from_parameters,
    live_parameter_values,
    model_parameters,
    node_parameters,
)
from .params_file import check_params_files
from .qos import clock_qos, diagnostics_qos, latched_qos, stream_qos
from .shutdown import stop_requested
from .sim_clock import ClockJumpedBack, ClockWaitInterrupted, ExternalClock, check_sim_time

DIAGNOSTICS_TYPE = "diagnostic_msgs/msg/DiagnosticArray"
CLOCK_TYPE = "rosgraph_msgs/msg/Clock"


def _scenario_summary(scenario: Scenario) -> tuple[int, str]:
    names: set[str] = set()
    for event in scenario.events:
        names.update(event.values)
    return len(names), (
        f"{len(scenario.events)} events over {scenario.duration:g} s changing "
        f"{', '.join(sorted(names)) or 'nothing'}"
    )


_TYPESTORE_LOCK = threading.Lock()


def _prepare_typestore() -> None:
    """Build the cached typestore once however many nodes start (the fleet's do at once)."""
    from ..recording.typestore import gearbox_typestore  # rosbags: imported here too

    with _TYPESTORE_LOCK:
        gearbox_typestore()


class GearboxSimNode(Node):
    """Publishes the simulated gearbox; see the module docstring and ``config/``.

    Raises :class:`ConfigError` (or rclpy's parameter exceptions) when the
    parameters given at start are invalid.
    """

    def __init__(
        self,
        interrupted: threading.Event | None = None,
        stats_window: float = 60.0,
        kernel_slots: AbstractContextManager | None = None,
        **kwargs: Any,
    ) -> None:
        # stats_window: s of chunks the lateness percentiles cover (the fleet: the whole run);
        # kernel_slots: held around each kernel call (the fleet's semaphore, GearboxSimulator)
        super().__init__(NODE_NAME, **kwargs)
        # lock order: _lock (session, schedule, outbox) before the recording's lock, never
        # the reverse; _lock is re-entrant because a parameter set may start a recording
        self._lock = threading.RLock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.failed = False
        self._syncing = False

        node_values = self._declare(node_parameters())
        # where callers may make the node read and write (see allowed_paths)
        self._allowed = AllowedDirectories(node_values["allowed_directories"])
        base = load_config(node_values["config_file"] or None)
        model_values = self._declare(model_parameters(base))
        config = config_from_parameters(base, model_values)
        self.chunk_duration = float(node_values["chunk_duration"])
        options = SessionOptions(
            chunk_duration=self.chunk_duration,
            fault_period=float(node_values["fault_period"]),
            frame_prefix=str(node_values["frame_prefix"])
            or namespace_frame_prefix(self.get_namespace()),
            warmup=float(node_values["warmup"]),
            channel_stats=bool(node_values["channel_stats"]),
            preview_rate=float(node_values["preview_rate"]),
            speed_ramp_rate=float(node_values["speed_ramp_rate_rpm_s"]),
            accel_sample_format=str(node_values["accel_sample_format"]),
        )
        self._rate_factor = float(node_values["rate_factor"])
        # use_sim_time (declared by rclpy): follow an external /clock (sim_clock.py)
        use_sim_time = bool(self.get_parameter("use_sim_time").value)
        check_sim_time(use_sim_time, self._rate_factor)
        self._sim_clock = ExternalClock(self, self._stop) if use_sim_time else None
        self._diag_period = float(node_values["diagnostics_period"])
        stream = stream_qos(self.chunk_duration, float(node_values["history_duration"]))
        self._stream_depth = stream.depth
        chunk_type = message_class(SIGNAL_CHUNK)
        self._publishers_by_topic = {
            TOPIC_ACCEL: self.create_publisher(chunk_type, TOPIC_ACCEL, stream),
            TOPIC_MESH: self.create_publisher(chunk_type, TOPIC_MESH, stream),
            TOPIC_TACHO: self.create_publisher(chunk_type, TOPIC_TACHO, stream),
            TOPIC_FAULT: self.create_publisher(
                message_class(FAULT_STATE), TOPIC_FAULT, latched_qos()
            ),
            TOPIC_DESCRIPTION: self.create_publisher(
                message_class(GEARBOX_DESCRIPTION), TOPIC_DESCRIPTION, latched_qos()
            ),
            TOPIC_OPERATING: self.create_publisher(
                message_class(OPERATING_POINT), TOPIC_OPERATING, latched_qos()
            ),
            # as tf2's StaticTransformBroadcaster: latched, one message with every frame
            TOPIC_TF_STATIC: self.create_publisher(TFMessage, TOPIC_TF_STATIC, latched_qos()),
            # time-series views of the accel chunks (summaries.py)
            TOPIC_STATS: self.create_publisher(message_class(CHANNEL_STATS), TOPIC_STATS, stream),
            TOPIC_PREVIEW: self.create_publisher(
                message_class(SIGNAL_PREVIEW),
                TOPIC_PREVIEW,
                stream_qos(
                    1.0 / max(options.preview_rate, 1.0), float(node_values["history_duration"])
                ),
            ),
        }
        self._diag_pub = self.create_publisher(DiagnosticArray, "/diagnostics", diagnostics_qos())
        self._foxglove = None  # optional Foxglove WebSocket server (foxglove_server.py)
        if int(node_values["foxglove_port"]) >= 0:
            from ..foxglove_server import FoxgloveStream

            self._foxglove = FoxgloveStream(
                int(node_values["foxglove_port"]), str(node_values["foxglove_host"]),
                self.get_namespace(),
            )  # fmt: skip
            self.get_logger().info(
                f"foxglove websocket server on ws://{self._foxglove.host}:{self._foxglove.port}"
            )
        # anything but real time: consumers follow the simulated time through /clock
        self._clock_pub = (
            self.create_publisher(Clock, "/clock", clock_qos())
            if self._rate_factor != 1.0
            else None
        )

        # the last divergence of the model (a rejected change, or a reset): ERROR
        # on /diagnostics until a later change is accepted or the node is reset
        self._model_error = ""

        self._sync_guard = self.create_guard_condition(self._sync_parameters)
        # a failed write stops the recording: the parameters then mirror it
        self._recording = LiveRecording(self._log, self._sync_guard.trigger)
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.create_service(Trigger, "~/reset", self._reset_callback)
        self.create_service(LoadScenario, "~/load_scenario", self._load_scenario_callback)
        self.create_service(StartRecording, "~/start_recording", self._start_recording_callback)
        self.create_service(Trigger, "~/stop_recording", self._stop_recording_callback)

        # The simulator last (~0.2 s with a warm numba cache; the publishers above are
        # discovered meanwhile), and sample 0 is "now" right after it: what comes between
        # them is on the way to the first chunk (issue 14 item 3)
        simulator = GearboxSimulator(config, warmup=options.warmup)
        if kernel_slots is not None:
            simulator.kernel_slots = kernel_slots
        self._schedule = Schedule(
            simulator.sample_rate,
            max(1, round(options.chunk_duration * simulator.sample_rate)),
            self._rate_factor,
            float(node_values["max_lag"]),
        )
        self._stats = PublishStats(self.chunk_duration, window=stats_window)

        wanted, give_up = int(node_values["wait_for_subscribers"]), time.monotonic() + 30.0
        pubs = self._publishers_by_topic.values()
        while sum(p.get_subscription_count() for p in pubs) < wanted and time.monotonic() < give_up:
            time.sleep(0.02)  # discovery runs in the middleware's threads
        if wanted:
            time.sleep(2.0)  # matched here is not yet matched there: let the readers match us
        # Sample 0 is acquired "now": as late as possible, so the first chunk is not due
        # before the node can publish it (nothing above may need the session).
        if self._sim_clock is not None:
            self.get_logger().info("use_sim_time: sample 0 is the first /clock time, waiting")
            start_ns = self._sim_clock.wait_first(self, interrupted)
        else:
            start_ns = time.time_ns()
        self._schedule.restart(time.monotonic_ns())
        self.session = SimulationSession(
            config, start_ns=start_ns, options=options, simulator=simulator
        )
        # messages to publish before the next chunk (description after a reset)
        with self._lock:
            self._outbox: list[Publication] = self.session.start_publications()

        if node_values["profile"]:
            self.session.load_profile(parse_profile(str(node_values["profile"]), config.operating))
            self.get_logger().info(f"profile {node_values['profile']}")
        if node_values["scenario_file"]:
            scenario = self._read_scenario("scenario_file", node_values["scenario_file"], config)
            self.session.load_scenario(scenario)
            self.get_logger().info(
                f"scenario {node_values['scenario_file']}: {_scenario_summary(scenario)[1]}"
            )
        if node_values["record"]:
            message = self._start_recording(str(node_values["record_directory"]))
            if not self._recording.active:
                raise ConfigError(f"record: {message}")
        self.get_logger().info(
            f"{NODE_NAME} {__version__}: {self.session.chunk_samples} samples per chunk at "
            f"{simulator.sample_rate:g} Hz, rate factor {self._rate_factor:g}, "
            f"fault: {self.session.fault_label.label}"
        )

    # ------------------------------------------------------------ parameters

    def _declare(self, params: Sequence[Any]) -> dict[str, Any]:
        values = {}
        for p in params:
            values[p.name] = self.declare_parameter(p.name, p.default, p.descriptor()).value
        return values

    def _on_set_parameters(self, params: list[Parameter]) -> SetParametersResult:
        """Validate a (possibly atomic) set; queue live values for the next chunk together.

        rclpy has already checked types, ranges and read-only flags. Here the
        combination is checked against the configuration the next chunk will
        use; a rejection changes nothing and gives the reason.
        """
        if self._syncing:  # the node itself mirroring the effective state
            return SetParametersResult(successful=True)
        values = {p.name: p.value for p in params}
        live = {k: v for k, v in values.items() if k in LIVE_PARAMETERS}
        with self._lock:
            try:
                changes = changed_live_values(self.session.pending_config(), live)
                if changes:
                    # validate the whole set before anything takes effect
                    pending = apply_live_values(self.session.pending_config(), changes)
                else:
                    pending = self.session.pending_config()
                profile = None
                if values.get("profile"):
                    profile = parse_profile(str(values["profile"]), pending.operating)
                scenario = None
                if values.get("scenario_file"):
                    scenario = self._read_scenario(
                        "scenario_file", values["scenario_file"], pending
                    )
                if "record_directory" in values:
                    self._allowed.check("record_directory", str(values["record_directory"]))
                if changes:
                    # one chunk from the current state on a copy: a change that makes
                    # the model diverge is refused here, with the guard's reason
                    # (with the speed ramp the change starts, not a jump of the set-point)
                    self.session.simulator.try_configuration(
                        pending, self.session.chunk_samples, self.session.profile_after(changes)
                    )
            except (ConfigError, DivergenceError) as error:
                return SetParametersResult(successful=False, reason=str(error))
            if "record" in values and bool(values["record"]) != self._recording.active:
                if values["record"]:
                    directory = values.get(
                        "record_directory", self.get_parameter("record_directory").value
                    )
                    message = self._start_recording(str(directory), values)
                    if not self._recording.active:
                        return SetParametersResult(successful=False, reason=message)
                else:
                    self._stop_recording()
            if changes:
                self.session.request(changes)
            if scenario is not None:
                self.session.load_scenario(scenario)
            if profile is not None or values.get("profile") == "":
                self.session.load_profile(profile)  # "": back to the configured point
        return SetParametersResult(successful=True)

    def _sync_parameters(self) -> None:
        """Mirror the effective state in the parameters (scenario steps, reset, recording).

        Runs on the executor thread (woken by a guard condition from the
        simulation thread), so it never races the parameter services.
        """
        with self._lock:
            want: dict[str, Any] = live_parameter_values(self.session.pending_config())
        want["record"] = self._recording.active
        update = [
            Parameter(name, value=value)
            for name, value in want.items()
            if self.get_parameter(name).value != value
        ]
        if update:
            self._syncing = True
            try:
                self.set_parameters(update)
            finally:
                self._syncing = False

    # ------------------------------------------------------------ services

    def _restart(self, start_ns: int) -> str:
        """Back to sample 0, stamped ``start_ns``; returns the fault label."""
        with self._lock:
            self._schedule.restart(time.monotonic_ns())
            self.session.start_ns = start_ns
            self.session.reset()
            self._model_error = ""
            # the description (and the frames) carry the new start stamp
            self._outbox.extend(self.session.start_publications())
            return self.session.fault_label.label

    def _restart_stamp_ns(self) -> int:
        """Stamp of a new sample 0: now (the /clock's now with use_sim_time)."""
        now = self._sim_clock.now_ns() if self._sim_clock is not None else None
        return time.time_ns() if now is None else now

    def _reset_callback(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        label = self._restart(self._restart_stamp_ns())
        self._sync_parameters()
        response.success = True
        response.message = f"reset to sample 0, fault: {label}"
        self.get_logger().info(response.message)
        return response

    def _load_scenario_callback(
        self, request: LoadScenario.Request, response: LoadScenario.Response
    ) -> Any:
        with self._lock:
            try:
                if request.scenario_yaml:
                    scenario = load_scenario(
                        text=request.scenario_yaml, config=self.session.pending_config()
                    )
                elif request.scenario_path:
                    scenario = self._read_scenario(
                        "scenario_path", request.scenario_path, self.session.pending_config()
                    )
                else:
                    raise ConfigError("give scenario_yaml (the text) or scenario_path")
            except ConfigError as error:
                response.success = False
                response.message = str(error)
                return response
            self.session.load_scenario(scenario)
            start = self.session.sample_index
        response.changes, summary = _scenario_summary(scenario)
        response.success = True
        response.message = f"scenario starts at sample {start}: {summary}"
        self.get_logger().info(response.message)
        return response

    def _start_recording_callback(
        self, request: StartRecording.Request, response: StartRecording.Response
    ) -> Any:
        if self._recording.active:
            response.success = False
            response.message = f"already recording to {self._recording.path}"
            response.path = self._recording.path
            return response
        directory = request.directory or str(self.get_parameter("record_directory").value)
        split = {
            "record_split_duration": request.split_duration
            or self.get_parameter("record_split_duration").value,
            "record_split_size_bytes": request.split_size_bytes
            or self.get_parameter("record_split_size_bytes").value,
        }
        message = self._start_recording(directory, split)
        response.success = self._recording.active
        response.message = message
        response.path = self._recording.path if response.success else ""
        self._sync_parameters()
        return response

    def _stop_recording_callback(self, request: Trigger.Request, response: Trigger.Response) -> Any:
        path = self._recording.path
        if not self._recording.active:
            error = self._recording.error
            response.success = False
            response.message = "not recording" + (f" (last error: {error})" if error else "")
            return response
        count = self._stop_recording()
        response.success = True
        response.message = f"{path} ({count} messages)"
        self._sync_parameters()
        return response

    def _read_scenario(self, name: str, path: str, config: Any) -> Scenario:
        """A scenario file named by a caller: inside the allowed directories, and
        its content never echoed back in an error (only positions and rules)."""
        resolved = self._allowed.readable_file(name, path)
        return load_scenario(path=resolved, config=config, echo=False)

    # ------------------------------------------------------------ recording

    def _start_recording(self, directory: str, values: dict[str, Any] | None = None) -> str:
        """Open a new bag under ``directory``; returns a message (the path or the error)."""
        values = values or {}

        def value(name: str) -> Any:
            return values[name] if name in values else self.get_parameter(name).value

        try:
            parent = self._allowed.check("record_directory", directory)
        except ConfigError as error:
            self.get_logger().error(str(error))
            return str(error)
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S")
        path = parent / f"gearbox_sim_{stamp}"
        suffix = 1
        while path.exists():
            suffix += 1
            path = parent / f"gearbox_sim_{stamp}_{suffix}"
        from ..recording.generate import run_metadata  # with the writer: when recording

        with self._lock:
            config = self.session.config
            first = self.session.initial_publications()
            metadata = run_metadata(
                config,
                self.session.options,
                source="live",
                start_ns=self.session.start_ns,
                extra={
                    "node": self.get_fully_qualified_name(),
                    "fault_at_start": self.session.fault_label.label,
                    "rate_factor": self._rate_factor,
                },
            )
        # description and fault state come first
        return self._recording.start(
            path, metadata, split_duration=float(value("record_split_duration")),
            split_size_bytes=int(value("record_split_size_bytes")),
            stream_depth=self._stream_depth, first=first,  # what the publishers offer
        )  # fmt: skip

    def _stop_recording(self) -> int:
        """Close the bag; returns the number of messages written."""
        return self._recording.stop()

    def _log(self, level: str, text: str) -> None:
        # one call site per severity: rclpy refuses a second severity from the same line
        if level == "error":
            self.get_logger().error(text)
        else:
            self.get_logger().info(text)

    def _resolved(self, topic: str) -> str:
        return self._publishers_by_topic[topic].topic_name

    def publish_summary(self) -> dict[str, Any]:
        """Chunks, late and skipped chunks and lateness percentiles (ms) so far."""
        p50, p99, worst = self._stats.lateness_percentiles()
        return {
            "node": self.get_fully_qualified_name(),
            "chunks": self._stats.chunks,
            "late_chunks": self._stats.late_chunks,
            "skipped_chunks": self._schedule.skipped_chunks,
            "lateness_p50_ms": p50 * 1e3,
            "lateness_p99_ms": p99 * 1e3,
            "lateness_max_ms": worst * 1e3,
            "step_time_mean_ms": self._stats.mean_step_time() * 1e3,
        }

    # ------------------------------------------------------------ simulation thread

    def start(self) -> None:
        """Start publishing (the simulation thread)."""
        self._thread = threading.Thread(target=self._run, name="gearbox_sim", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        """Stop the simulation thread and close a running recording."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=10.0)
        self._stop_recording()
        if self._foxglove is not None:
            self._foxglove.stop()

    def _run(self) -> None:
        try:
            self._loop()
        except Exception:  # noqa: BLE001 - the node must say why it stopped, then exit non-zero
            self.get_logger().fatal("simulation thread failed:\n" + traceback.format_exc())
            self.failed = True

    def _loop(self) -> None:
        schedule = self._schedule
        next_diag = time.monotonic() + self._diag_period
        last_fault_id = self.session.fault_label.id
        typestore_pending = True
        while not self._stop.is_set():
            with self._lock:
                t0 = time.perf_counter()
                step = self._guarded_step()  # a reset there queues its start publications
                pubs = self._outbox + step
                step_time = time.perf_counter() - t0
                self._outbox = []
                error = self.session.last_error
                rejected = self.session.rejected
                fault_id = self.session.fault_label.id
                end_index = self.session.sample_index
                deadline = schedule.deadline_ns(end_index)
                generation = schedule.generation
                clock_ns = self.session.stamp_ns(end_index)
            if error:
                self.get_logger().warning(f"scenario change dropped: {error}")
            if rejected:
                self._model_error = rejected
                self.get_logger().error(rejected)
                self._sync_guard.trigger()  # the parameters go back with the configuration
            if fault_id != last_fault_id:
                last_fault_id = fault_id
                if not rejected:
                    self._model_error = ""
                self._sync_guard.trigger()  # parameters follow scenario changes
            messages = [(pub, to_message(pub)) for pub in pubs]
            lateness = None
            if self._sim_clock is not None:  # due when /clock has passed its last sample
                try:
                    lag = self._sim_clock.wait_until(clock_ns)
                except ClockJumpedBack as jump:  # a looping replay: this chunk is void
                    self.get_logger().warning(f"{jump}: restarting at sample 0 from there")
                    self._restart(jump.now_ns)
                    self._sync_guard.trigger()  # parameters mirror the reset
                    continue
                if lag is None:
                    break
                lateness = lag / 1e9
            elif deadline is not None:
                wait = (deadline - time.monotonic_ns()) / 1e9
                if wait > 0 and self._stop.wait(wait):
                    break
                lag = time.monotonic_ns() - deadline
                with self._lock:
                    if schedule.give_up_lag(lag, generation):
                        self.get_logger().warning(
                            f"{lag / 1e9:.2f} s behind schedule: restarting the schedule from now"
                        )
                lateness = lag / 1e9
            recorded: list[tuple[str, str, Any]] = []
            if self._clock_pub is not None:
                clock = Clock(clock=time_from_ns(clock_ns))
                self._clock_pub.publish(clock)
                recorded.append(("/clock", CLOCK_TYPE, clock))
            for pub, msg in messages:
                publisher = self._publishers_by_topic[pub.topic]
                publisher.publish(msg)
                recorded.append((publisher.topic_name, pub.type_name, msg))
            if self._foxglove is not None:
                self._foxglove.log(pubs)
            self._stats.add(lateness, step_time, schedule.period_ns / 1e9)
            now = time.monotonic()
            if now >= next_diag:
                # absolute too, but never more than one period behind (after a stall)
                next_diag = max(next_diag + self._diag_period, now)
                diag = self._diagnostics(now, clock_ns)
                self._diag_pub.publish(diag)
                recorded.append(("/diagnostics", DIAGNOSTICS_TYPE, diag))
            self._recording.record(recorded, pubs[-1].stamp_ns, self._resolved)
            if typestore_pending:
                # the recordings' typestore (~0.1 s of Python, cached) is built beside the
                # stream, once the first chunk is out: before it, it delayed the first
                # chunk (~10 ms of GIL waits in its publishing); when a recording starts it
                # would hold the GIL for a whole chunk. Here the simulation thread waits at
                # most the interpreter's switch interval (5 ms) each time it needs the GIL
                typestore_pending = False
                threading.Thread(
                    target=_prepare_typestore, name="gearbox_typestore", daemon=True
                ).start()

    def _guarded_step(self) -> list[Any]:
        """One session step; if the accepted configuration itself diverges (no
        change to take back), start again from the start configuration."""
        try:
            return self.session.step()
        except DivergenceError as error:
            message = f"{error}; reset to the start configuration"
            self.get_logger().error(message)
            with self._lock:  # re-entrant: the loop holds it already
                self._restart(self._restart_stamp_ns())  # queues description and frames
                self._model_error = message  # after _restart, which clears it
            self._sync_guard.trigger()
            return self.session.step()

    # ------------------------------------------------------------ diagnostics

    def _diagnostics(self, wall_now: float, sim_ns: int) -> DiagnosticArray:
        stats, schedule = self._stats, self._schedule
        p50, p99, worst = stats.lateness_percentiles()
        rtf = stats.real_time_factor(wall_now)
        with self._lock:
            label = self.session.fault_label
            index = self.session.sample_index
            scenario = self.session.scenario_active
        if self._sim_clock is not None:
            clock = "sim"
        elif self._rate_factor == 1.0:
            clock = "real"
        else:
            clock = "paced" if schedule.paced else "unpaced"
        sim = SimulationStatus(
            clock=clock, rate_factor=self._rate_factor, real_time_factor=rtf,
            chunk_duration=self.chunk_duration, chunks=stats.chunks,
            late_chunks=stats.late_chunks, skipped_chunks=schedule.skipped_chunks,
            skipped_time_s=schedule.skipped_ns / 1e9,
            lateness_ms=(p50 * 1e3, p99 * 1e3, worst * 1e3),
            step_time_mean_ms=stats.mean_step_time() * 1e3, sample_index=index,
            fault_id=label.id, fault_label=label.label, scenario_active=scenario,
            model_error=self._model_error,
        )  # fmt: skip
        # wall time in real time; the simulated time when /clock is published
        stamp = time.time_ns() if self._clock_pub is None else sim_ns
        if self._sim_clock is not None:
            stamp = self._sim_clock.now_ns() or sim_ns
        return diagnostic_array(sim, self._recording.status(), self.get_fully_qualified_name(),
                                stamp)  # fmt: skip


def main(args: list[str] | None = None) -> int:
    """Entry point ``gearbox_sim_node``: run until SIGINT or SIGTERM, then exit 0."""
    # our own handlers: stop the simulation thread and close the bag before rclpy shuts down
    stop = threading.Event()

    def on_signal(signum: int, frame: Any) -> None:
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    if stop_requested():  # a signal while the entry point was importing us
        return 0
    # a missing or malformed parameter file: one line and exit 2 (rcl would print a
    # multi-line error from C, or keep the last of two duplicate keys without a word)
    try:
        check_params_files(sys.argv if args is None else args)
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as error:  # noqa: BLE001 - bad command line: say why, exit 2
        print(f"{NODE_NAME}: error: {str(error).strip().splitlines()[0]}", file=sys.stderr)
        return 2
    try:
        node = GearboxSimNode(interrupted=stop)
    except ClockWaitInterrupted:  # stopped before the first /clock: nothing ran
        rclpy.try_shutdown()
        return 0
    except Exception as error:  # noqa: BLE001 - invalid start parameters: say why, exit 2
        print(f"{NODE_NAME}: error: {error}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    node.start()
    try:
        while not stop.is_set() and not node.failed:
            # short timeout: Python runs signal handlers only between these waits
            executor.spin_once(timeout_sec=0.1)
    finally:
        node.stop()
        node.get_logger().info("stopped")
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()
    return 1 if node.failed else 0


if __name__ == "__main__":
    sys.exit(main())
