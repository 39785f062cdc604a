"""The README's colcon instructions, followed as a ROS user would.

A temporary workspace gets the repository in ``src/gearbox_sim_ros``, and
``colcon build --base-paths src src/gearbox_sim_ros/msg_defs`` builds both
packages against the underlay (this venv's ROS 2 wheels: what sourcing a ROS
install's setup.bash provides is ``AMENT_PREFIX_PATH`` and
``CMAKE_PREFIX_PATH``). Then, with the overlay's ``install/local_setup.bash``
sourced, the packages, messages and share files must come from the overlay,
and the node must run from ``install/gearbox_sim_ros/lib/gearbox_sim_ros``
(where ``ros2 run`` looks). The build takes ~40 s on a quiet machine, once per
test session.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import rclpy
from gearbox_sim_msgs.msg import SignalChunk
from rclpy.executors import SingleThreadedExecutor

from gearbox_sim_ros.ros.environment import ros_environment
from gearbox_sim_ros.ros.qos import stream_qos

REPO = Path(__file__).resolve().parents[1]
#: what the README's colcon command is (checked against the README below)
COLCON_ARGS = ["build", "--base-paths", "src", "src/gearbox_sim_ros/msg_defs"]
IGNORE = shutil.ignore_patterns(".venv*", ".git", "build", "install", "log", "__pycache__",
                                "*.egg-info", ".pytest_cache", ".ruff_cache")  # fmt: skip

pytestmark = pytest.mark.timeout(900)


@pytest.fixture(scope="session")
def overlay(tmp_path_factory) -> tuple[Path, dict[str, str]]:
    """(workspace, environment with the overlay sourced), built once per session."""
    ws = tmp_path_factory.mktemp("colcon_ws")
    shutil.copytree(REPO, ws / "src" / "gearbox_sim_ros", ignore=IGNORE)
    env = ros_environment()
    env["AMENT_PREFIX_PATH"] = env["CMAKE_PREFIX_PATH"] = sys.prefix  # the underlay
    build = subprocess.run(
        [str(Path(sys.executable).parent / "colcon"), *COLCON_ARGS],
        cwd=ws, env=env, capture_output=True, text=True, timeout=800,
    )  # fmt: skip
    assert build.returncode == 0, build.stdout[-3000:] + build.stderr[-3000:]
    assert "2 packages finished" in build.stdout, build.stdout
    dump = subprocess.run(
        ["bash", "-c", "source install/local_setup.bash && env -0"],
        cwd=ws, env=env, capture_output=True, timeout=60,
    )  # fmt: skip
    assert dump.returncode == 0, dump.stderr
    sourced = dict(
        item.split("=", 1) for item in dump.stdout.decode().split("\0") if "=" in item
    )
    return ws, sourced


def test_readme_gives_this_colcon_command():
    assert "colcon " + " ".join(COLCON_ARGS) in (REPO / "README.md").read_text()


def test_packages_messages_and_share_files_resolve_in_the_overlay(overlay):
    ws, env = overlay
    probe = (
        "import json, gearbox_sim_ros, gearbox_sim_msgs.msg\n"
        "from ament_index_python.packages import get_package_share_directory as share\n"
        "print(json.dumps({'code': gearbox_sim_ros.__file__,"
        " 'msgs': gearbox_sim_msgs.msg.__file__,"
        " 'share': share('gearbox_sim_ros'), 'msgs_share': share('gearbox_sim_msgs')}))"
    )
    # from the workspace: python -c puts the working directory first on sys.path
    result = subprocess.run(
        [sys.executable, "-c", probe], cwd=ws, env=env, capture_output=True, text=True,
        timeout=60,
    )  # fmt: skip
    assert result.returncode == 0, result.stderr
    where = {k: Path(v) for k, v in json.loads(result.stdout).items()}
    install = ws / "install"
    for key, package in (("code", "gearbox_sim_ros"), ("msgs", "gearbox_sim_msgs"),
                         ("share", "gearbox_sim_ros"), ("msgs_share", "gearbox_sim_msgs")):
        assert where[key].is_relative_to(install / package), (key, where[key])  # fmt: skip
    share = where["share"]
    assert (share / "launch" / "gearbox_sim.launch.py").is_file()
    for name in ("gearbox_sim_node.yaml", "monitor_node.yaml", "gearbox.yaml"):
        assert (share / "config" / name).is_file(), name
    assert (share / "package.xml").read_text() == (REPO / "package.xml").read_text()
    assert (where["msgs_share"] / "msg" / "SignalChunk.msg").is_file()


def test_the_node_and_the_client_run_from_the_overlay(overlay):
    """What ``ros2 run gearbox_sim_ros gearbox_sim_node`` starts, with the overlay's files."""
    ws, env = overlay
    lib = ws / "install" / "gearbox_sim_ros" / "lib" / "gearbox_sim_ros"
    for name in ("gearbox_sim_node", "gearbox-ros", "gearbox-sim", "gearbox_monitor_node",
                 "gearbox_recorder", "gearbox_player"):
        assert os.access(lib / name, os.X_OK), name  # fmt: skip
    params = ws / "install" / "gearbox_sim_ros" / "share" / "gearbox_sim_ros" / "config"
    node = subprocess.Popen(
        [str(lib / "gearbox_sim_node"), "--ros-args", "--params-file",
         str(params / "gearbox_sim_node.yaml"), "-r", "__ns:=/overlay"],
        env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    ros_environment()
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=int(env["ROS_DOMAIN_ID"]))
    watch = rclpy.create_node(f"overlay_watch_{os.getpid()}", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(watch)
    chunks: list[SignalChunk] = []
    watch.create_subscription(SignalChunk, "/overlay/gearbox/accel", chunks.append,
                              stream_qos(0.1))  # fmt: skip
    try:
        end = time.monotonic() + 90
        while not chunks and time.monotonic() < end and node.poll() is None:
            executor.spin_once(timeout_sec=0.05)
        assert chunks, node.communicate(timeout=20) if node.poll() is not None else "no chunk"
        # the running node uses the overlay's message library, not the underlay's
        maps = Path(f"/proc/{node.pid}/maps").read_text()
        assert str(ws / "install" / "gearbox_sim_msgs") in maps
        got = subprocess.run(
            [str(lib / "gearbox-ros"), "--node", "/overlay/gearbox_sim", "get", "sample_rate"],
            env=env, capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert got.returncode == 0 and "sample_rate: 51200.0" in got.stdout, got
    finally:
        if node.poll() is None:
            node.send_signal(signal.SIGINT)
        _, err = node.communicate(timeout=30)
        executor.shutdown()
        watch.destroy_node()
        rclpy.try_shutdown(context=context)
    assert node.returncode == 0, err
