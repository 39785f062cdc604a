"""Where the node may read and write, and its one-line start-up errors.

A real node process on the private domain, confined by
``allowed_directories`` to one temporary directory, is asked through the real
client (``gearbox-ros``) and its services to record into, and load scenarios
from, places inside and outside it: plainly outside, through ``..``, through a
symlink. Nothing may be created outside, and a rejected scenario file's
content never comes back in the answer.
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path

import pytest
from test_sim_node import Observer, stop_node  # noqa: I001 - the shared node helpers

from gearbox_sim_ros.ros.allowed_paths import AllowedDirectories, PathNotAllowed
from gearbox_sim_ros.ros.environment import ros_environment

REPO = Path(__file__).resolve().parents[1]
PARAMS = REPO / "config" / "gearbox_sim_node.yaml"
BIN = Path(sys.executable).parent
NAMESPACE = "/t_paths"
TARGET = f"{NAMESPACE}/gearbox_sim"
SECRET = "TOPSECRET_4711"  # in files the node must not echo

pytestmark = pytest.mark.timeout(180)


def _node(*params: str, namespace: str = NAMESPACE) -> subprocess.Popen:
    args = [str(BIN / "gearbox_sim_node"), "--ros-args", "--params-file", str(PARAMS),
            "-r", f"__ns:={namespace}"]  # fmt: skip
    for p in params:
        args += ["-p", p]
    return subprocess.Popen(
        args, env=ros_environment(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def _client(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [str(BIN / "gearbox-ros"), "--node", TARGET, "--timeout", "30", *argv],
        env=ros_environment(), capture_output=True, text=True, timeout=90,
    )  # fmt: skip


@pytest.fixture(scope="module")
def layout(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("paths")
    allowed, outside = root / "allowed", root / "outside"
    allowed.mkdir()
    outside.mkdir()
    (allowed / "link").symlink_to(outside, target_is_directory=True)
    (outside / "secret.yaml").write_text(f"- at: 0\n  set: {{{SECRET}: 1.0}}\n")
    (allowed / "not_a_scenario.yaml").write_text(f"- at: 0\n  set: {{{SECRET}: 1.0}}\n")
    (allowed / "broken.yaml").write_text(f"{SECRET}: [unclosed\n")
    (allowed / "bad_value.yaml").write_text(f"- at: 0\n  set: {{speed_rpm: {SECRET}}}\n")
    (allowed / "good.yaml").write_text("- at: 0\n  set: {noise_std: 0.1}\n")
    return {"root": root, "allowed": allowed, "outside": outside}


@pytest.fixture(scope="module")
def node(layout):
    proc = _node(f"allowed_directories:=['{layout['allowed']}']")
    observer = Observer()
    try:
        # ready when its parameter service answers (the client waits for it)
        values = observer.client(TARGET).get(["allowed_directories"])
        assert values["allowed_directories"] == [str(layout["allowed"])], proc.poll()
        yield observer
    finally:
        observer.close()
        code, _, err = stop_node(proc)
        assert code == 0, err


def _created(outside: Path) -> list[Path]:
    return [p for p in outside.rglob("*") if p.name != "secret.yaml"]


def test_recording_outside_the_allowed_directories_is_rejected(node, layout):
    allowed, outside = layout["allowed"], layout["outside"]
    result = _client("record", "start", str(outside / "bags"))  # the real command line
    assert result.returncode == 1, result
    assert "outside the allowed directories" in result.stderr, result.stderr
    assert str(allowed) in result.stderr  # says where it may write
    assert "Traceback" not in result.stderr
    client = node.client(TARGET)
    for directory in (allowed / ".." / "outside" / "bags", allowed / "link", allowed / "link/x"):
        response = client.start_recording(str(directory))
        assert not response.success and response.path == ""
        assert "outside the allowed directories" in response.message, response.message
    assert _created(outside) == []
    # the parameter route is closed too, and the rejected value is not taken
    ok, reasons = client.set({"record_directory": str(outside)})
    assert not ok and "outside the allowed directories" in reasons[0], reasons
    assert client.get(["record_directory"]) == {"record_directory": "."}
    ok, reasons = client.set({"record": True, "record_directory": str(allowed / "link")})
    assert not ok and "outside the allowed directories" in reasons[0], reasons
    assert client.get(["record"]) == {"record": False}
    assert _created(outside) == []


def test_recording_inside_is_accepted(node, layout):
    bags = layout["allowed"] / "bags"
    result = _client("record", "start", str(bags))
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().startswith(str(bags / "gearbox_sim_"))
    stopped = node.client(TARGET).stop_recording()
    assert stopped.success, stopped.message
    (bag,) = bags.iterdir()
    assert (bag / "metadata.yaml").is_file()


def test_scenario_files_are_confined_and_never_echoed(node, layout):
    allowed, outside = layout["allowed"], layout["outside"]
    client = node.client(TARGET)
    for path in (outside / "secret.yaml", allowed / "link" / "secret.yaml",
                 allowed / ".." / "outside" / "secret.yaml"):  # fmt: skip
        response = client.load_scenario(path=str(path))
        assert not response.success
        assert "outside the allowed directories" in response.message, response.message
        assert SECRET not in response.message
        ok, reasons = client.set({"scenario_file": str(path)})
        assert not ok and "outside the allowed directories" in reasons[0], reasons
    result = _client("set", f"scenario_file={outside / 'secret.yaml'}")  # the command line
    assert result.returncode == 1 and "outside the allowed directories" in result.stderr
    assert SECRET not in result.stderr + result.stdout
    # inside, but not a valid scenario: the reason names the position, not the content
    rejected = {"not_a_scenario.yaml": "unknown parameter", "broken.yaml": "not valid YAML",
                "bad_value.yaml": "wrong type"}  # fmt: skip
    for name, reason in rejected.items():
        response = client.load_scenario(path=str(allowed / name))
        assert not response.success
        assert reason in response.message, response.message
        assert SECRET not in response.message, response.message
        ok, reasons = client.set({"scenario_file": str(allowed / name)})
        assert not ok and reason in reasons[0] and SECRET not in reasons[0], reasons
    response = client.load_scenario(path=str(allowed / "good.yaml"))
    assert response.success, response.message
    assert response.changes == 1


def test_start_up_errors_are_one_line(layout, tmp_path):
    """Recording at start outside the allowed directories, and bad parameter files."""
    outside = layout["outside"]
    proc = _node(
        "record:=true", f"record_directory:={outside / 'at_start'}",
        f"allowed_directories:=['{layout['allowed']}']", namespace="/t_paths_start",
    )  # fmt: skip
    code, _, err = stop_node_after_exit(proc)
    assert code == 2, err
    assert "outside the allowed directories" in err and "Traceback" not in err
    assert not (outside / "at_start").exists()
    duplicate = tmp_path / "dup.yaml"
    duplicate.write_text("gearbox_sim:\n  ros__parameters:\n    speed_rpm: 1000.0\n"
                         "    speed_rpm: 1200.0\n")  # fmt: skip
    broken = tmp_path / "broken.yaml"
    broken.write_text("gearbox_sim:\n  ros__parameters: [1,\n")
    for params_file, reason in (
        (tmp_path / "missing.yaml", "cannot be read: No such file or directory"),
        (duplicate, "duplicate key 'speed_rpm' at line 4"),
        (broken, "is not valid YAML"),
    ):
        result = subprocess.run(
            [str(BIN / "gearbox_sim_node"), "--ros-args", "--params-file", str(params_file)],
            env=ros_environment(), capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert result.returncode == 2, result
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and reason in lines[0], result.stderr
        assert str(params_file) in lines[0]


def stop_node_after_exit(proc: subprocess.Popen) -> tuple[int, str, str]:
    """A node expected to exit by itself; stopped if it does not within a minute."""
    try:
        out, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
    return proc.returncode, out, err


def test_the_rule_resolves_dotdot_symlinks_and_relative_paths(tmp_path):
    (tmp_path / "ok").mkdir()
    (tmp_path / "ok" / "up").symlink_to(tmp_path)
    rule = AllowedDirectories(["ok"], cwd=tmp_path)
    assert rule.check("d", "ok/new/deeper") == tmp_path / "ok" / "new" / "deeper"
    assert rule.check("d", str(tmp_path / "ok")) == tmp_path / "ok"
    for bad in ("ok/../elsewhere", "ok/up/elsewhere", "ok/new/../../x", "/", "okay"):
        with pytest.raises(PathNotAllowed, match="outside the allowed directories"):
            rule.check("d", bad)
