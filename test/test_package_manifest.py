"""package.xml declares what the installed code imports, and nothing it does not.

Reads the installed package (the venv's site-packages and share/, not the
source tree), collects every module its code imports (statically, with ast),
and maps each to a rosdep key: a ROS package keeps its name, a Python library
takes its rosdistro key from the table below. Keys without a rosdistro entry
must be mapped by the repository's rosdep YAML.
"""

from __future__ import annotations

import ast
import re
import sys
import sysconfig
import xml.etree.ElementTree as ET
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
PACKAGE = "gearbox_sim_ros"

#: Python libraries (import name) -> rosdep key, as in rosdistro's python.yaml
PYTHON_KEYS = {
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "numba": "python3-numba",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "tqdm": "python3-tqdm",
    "rosbags": "python3-rosbags-pip",
    "mcap": "python3-mcap-pip",
    "h5py": "python3-h5py",
    "pytest": "python3-pytest",  # the installed pytest plugin (gearbox_sim fixture)
    "dask": "python3-dask-pip",
    "distributed": "python3-distributed-pip",
    "xarray": "python3-xarray-pip",
    "pyarrow": "python3-pyarrow-pip",
    "h5netcdf": "python3-h5netcdf-pip",
    "foxglove": "python3-foxglove-sdk-pip",
}
#: keys rosdistro does not have: the repository's rosdep YAML maps them (to pip)
LOCAL_KEYS = {
    "python3-mcap-pip": "mcap",
    "python3-dask-pip": "dask",
    "python3-distributed-pip": "distributed",
    "python3-xarray-pip": "xarray",
    "python3-pyarrow-pip": "pyarrow",
    "python3-h5netcdf-pip": "h5netcdf",
    "python3-foxglove-sdk-pip": "foxglove-sdk",
}
INTERFACE_TYPE = re.compile(r"([a-z][a-z0-9_]*)/(?:msg|srv|action)/[A-Z][A-Za-z0-9]*")
#: ROS packages the code imports that have no wheel on these machines
ROS_WITHOUT_WHEELS = {"launch", "launch_ros"}


def _imported_modules(path: Path) -> set[str]:
    """Top-level names of the absolute imports in one file, and of the interface
    packages named in type strings (``"geometry_msgs/msg/Vector3"``): messages are
    also built from their type name (``importlib`` at run time, or rosbags)."""
    tree = ast.parse(path.read_text(), str(path))
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            match = INTERFACE_TYPE.fullmatch(node.value)
            if match:
                names.add(match.group(1))
    return names


def _installed_files() -> list[Path]:
    code = Path(sysconfig.get_paths()["purelib"]) / PACKAGE
    launch = Path(sys.prefix) / "share" / PACKAGE / "launch"
    files = sorted(code.rglob("*.py")) + sorted(launch.glob("*.py"))
    assert code.is_dir() and list(launch.glob("*.py")), "run scripts/setup.sh first"
    return files


def _declared(kind: str) -> set[str]:
    root = ET.parse(REPO / "package.xml").getroot()
    return {e.text.strip() for e in root.findall(kind)}


def _is_ros_package(name: str) -> bool:
    """Installed as a ROS package (share/<name>/package.xml) in some prefix."""
    prefixes = [Path(sys.prefix)]
    return any((p / "share" / name / "package.xml").is_file() for p in prefixes)


def test_exec_depends_are_exactly_the_imports_of_the_installed_code():
    third_party: set[str] = set()
    for path in _installed_files():
        third_party |= _imported_modules(path)
    third_party -= set(sys.stdlib_module_names) | {PACKAGE, "__future__"}
    required = set()
    for name in sorted(third_party):
        if name in PYTHON_KEYS:
            required.add(PYTHON_KEYS[name])
        else:
            # anything else must be a ROS package; a new Python library lands here
            # and fails until it gets its key in PYTHON_KEYS and package.xml
            assert _is_ros_package(name) or name in ROS_WITHOUT_WHEELS, (
                f"{name} is imported but is neither a ROS package nor a known Python library"
            )
            required.add(name)
    declared = _declared("exec_depend")
    assert sorted(required - declared) == [], "imported but not declared in package.xml"
    assert sorted(declared - required) == [], "declared in package.xml but never imported"
    # the launch file's packages and the once missing ones are among them
    assert {"launch", "launch_ros", "rcl_interfaces", "python3-numba", "tf2_msgs"} <= declared


def test_keys_without_rosdistro_entry_are_in_the_repository_rosdep_yaml():
    rules = yaml.safe_load((REPO / "rosdep" / "gearbox_sim_ros.yaml").read_text())
    pins = dict(
        line.split("==")
        for line in (REPO / "requirements.txt").read_text().splitlines()
        if "==" in line and not line.startswith("#")
    )
    for key, pip_name in LOCAL_KEYS.items():
        assert key in _declared("exec_depend")
        for os_name in ("debian", "ubuntu"):
            assert rules[key][os_name]["pip"]["packages"] == [pip_name], (key, os_name)
        assert pip_name in pins, f"{pip_name} is not pinned in requirements.txt"
