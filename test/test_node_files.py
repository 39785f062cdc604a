"""The node's data files: the launch file compiles; the parameter file matches the node."""

from __future__ import annotations

import ast
from pathlib import Path

import yaml

from gearbox_sim_ros.model.config import GearboxConfig
from gearbox_sim_ros.ros.parameters import (
    config_from_parameters,
    model_parameters,
    node_parameters,
)

REPO = Path(__file__).resolve().parents[1]


def test_launch_file_compiles_and_starts_the_node():
    path = REPO / "launch" / "gearbox_sim.launch.py"
    source = path.read_text()
    compile(source, str(path), "exec")  # launch/launch_ros cannot be imported here
    tree = ast.parse(source)
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions
    assert 'executable="gearbox_sim_node"' in source
    assert "gearbox_sim_node.yaml" in source


def test_parameter_file_sets_every_parameter_to_its_default():
    data = yaml.safe_load((REPO / "config" / "gearbox_sim_node.yaml").read_text())
    # /** so that the file applies under any namespace
    assert list(data) == ["/**"]
    values = data["/**"]["ros__parameters"]
    declared = {p.name: p for p in node_parameters() + model_parameters(GearboxConfig())}
    assert set(values) == set(declared)
    for name, p in declared.items():
        # the exact type matters: ROS rejects 20 for a double parameter
        assert type(values[name]) is p.kind, f"{name}: {values[name]!r} is not a {p.kind}"
        assert values[name] == p.default, name


def test_descriptors_have_ranges_and_read_only_flags():
    params = {p.name: p for p in node_parameters() + model_parameters(GearboxConfig())}
    for name in ("sample_rate", "config_file", "chunk_duration", "pinion_teeth", "module_mm"):
        assert params[name].descriptor().read_only, name
    for name in ("speed_rpm", "spall_width_mm", "spall_tooth", "noise_std", "record"):
        assert not params[name].descriptor().read_only, name
    d = params["spall_width_mm"].descriptor()
    assert d.floating_point_range[0].step == 0.0
    assert d.floating_point_range[0].to_value == 50.0  # the contact width
    # the widest over the members the spall can be on (the 53-tooth gear); the node
    # checks the member in effect (test_sim_node.py)
    assert params["spall_tooth"].descriptor().integer_range[0].to_value == 52
    assert all(p.descriptor().description for p in params.values())


def test_node_manufacturing_parameters_reach_the_configuration():
    params = {p.name: p for p in model_parameters(GearboxConfig())}
    for name in ("ideal", "accuracy_grade", "manufacturing_seed"):
        assert params[name].descriptor().read_only, name
    assert params["ideal"].default is False  # the realistic gearbox is the node's default
    grade = params["accuracy_grade"].descriptor().integer_range[0]
    assert (grade.from_value, grade.to_value) == (1, 11)
    config = config_from_parameters(
        GearboxConfig(), {"ideal": True, "accuracy_grade": 8, "manufacturing_seed": 5}
    )
    assert config.manufacturing.ideal and config.manufacturing.accuracy_grade == 8
    assert config.manufacturing.seed == 5
    assert not config_from_parameters(GearboxConfig(), {}).manufacturing.ideal
