"""Every ROS entry point ends with exit code 0 and no traceback on SIGINT and SIGTERM.

A process manager, a launch file or ``timeout`` sends SIGTERM; Ctrl-C sends
SIGINT. Each command is started from its installed entry point on the private
domain, the signal is sent once its node is in the ROS graph (so rclpy is up
and the command is working), and its exit code and stderr are checked.
``gearbox_sim_node`` is covered by test_sim_node.py's
``test_sigint_and_sigterm_end_cleanly``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy

from gearbox_sim_ros.model.config import GearboxConfig
from gearbox_sim_ros.recording.generate import generate_bag
from gearbox_sim_ros.ros.environment import ros_environment

BIN = Path(sys.executable).parent
REPO = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.timeout(120)


@pytest.fixture(scope="module")
def graph():
    """An rclpy node in this process, to see the others appear in the graph."""
    ros_environment()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(os.environ["ROS_DOMAIN_ID"]))
    node = rclpy.create_node(f"signal_watch_{os.getpid()}", context=context)
    yield node
    node.destroy_node()
    rclpy.try_shutdown(context=context)


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("player") / "bag"
    generate_bag(path, GearboxConfig(), 0.3, start_ns=0)
    return path


def _wait_for_node(graph, proc: subprocess.Popen, name: str, timeout: float = 60.0) -> None:  # noqa: ANN001
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise AssertionError(f"exited early ({proc.returncode}): {proc.communicate()}")
        if name in {n for n, _ in graph.get_node_names_and_namespaces()}:
            return
        time.sleep(0.1)
    proc.kill()
    raise AssertionError(f"node {name} did not appear: {proc.communicate()}")


def _command(kind: str, tag: str, bag: Path) -> tuple[list[str], str | None]:
    """(argv, node name to wait for; None: its name holds the pid)."""
    remap = ["--ros-args", "-r", f"__node:={tag}"]
    if kind == "gearbox-ros":
        return [str(BIN / "gearbox-ros"), "summary", "--namespace", f"/{tag}"], None
    if kind == "gearbox_recorder":
        return [str(BIN / "gearbox_recorder"), "--all", "--out", str(bag.parent / tag),
                *remap], tag  # fmt: skip
    if kind == "gearbox_player":
        return [str(BIN / "gearbox_player"), str(bag), "--loop", *remap], tag
    if kind == "gearbox_monitor_node":
        return [str(BIN / "gearbox_monitor_node"), "--ros-args", "--params-file",
                str(REPO / "config" / "monitor_node.yaml"), "-r", f"__node:={tag}",
                "-r", f"__ns:=/{tag}"], tag  # fmt: skip
    if kind == "gearbox-sim demo":
        return [str(BIN / "gearbox-sim"), "demo", "--out", str(bag.parent / tag)], None
    raise ValueError(kind)


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize(
    "kind",
    ["gearbox-ros", "gearbox_recorder", "gearbox_player", "gearbox_monitor_node",
     "gearbox-sim demo"],
)  # fmt: skip
def test_entry_point_exits_0_without_traceback(graph, bag, kind, sig):
    tag = f"sig_{kind.replace('-', '_').replace(' ', '_')}_{sig.name.lower()}"
    argv, name = _command(kind, tag, bag)
    proc = subprocess.Popen(
        argv, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    if name is None:  # gearbox-ros and the demo name their node after their pid
        name = ("gearbox_ros_client_" if kind == "gearbox-ros" else "gearbox_sim_demo_")
        name += str(proc.pid)
    try:
        _wait_for_node(graph, proc, name)
        time.sleep(0.5)  # inside its work loop (spinning, playing, waiting for data)
        assert proc.poll() is None, proc.communicate()
        proc.send_signal(sig)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, f"{kind} on {sig.name}: exit {proc.returncode}\n{err}"
    assert "Traceback" not in err + out, err
    assert "ExternalShutdownException" not in err
    if kind == "gearbox-sim demo":
        # the demo stops its node before it exits
        assert "node stopped with SIGINT, exit code 0" in out, out
