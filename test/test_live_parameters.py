"""The live-parameter registry: derived from the configuration, read by every consumer."""

from __future__ import annotations

import argparse
import dataclasses
from dataclasses import dataclass

import numpy as np
import pytest

from gearbox_sim_ros.commands._options import add_model_options, config_from_args
from gearbox_sim_ros.live_parameters import LIVE_PARAMETERS, build_registry
from gearbox_sim_ros.model.config import (
    ConfigError,
    FaultConfig,
    GearboxConfig,
    _choice,
    _limit,
    _switch,
    validate,
)
from gearbox_sim_ros.recording.sweep import grid_cases
from gearbox_sim_ros.ros.parameters import model_parameters
from gearbox_sim_ros.session import SessionOptions, SimulationSession
from gearbox_sim_ros.stream import TOPIC_FAULT, TOPIC_OPERATING


def test_the_paper_gearbox_has_the_live_parameters_the_readme_names():
    expected = {
        "speed_rpm": ("operating.speed_rpm", 1.0, "rpm", "operating"),
        "load_torque_nm": ("operating.load_torque", 1.0, "N m", "operating"),
        "spall_length_mm": ("fault.spall.length", 1e-3, "mm", "fault"),
        "spall_width_mm": ("fault.spall.width", 1e-3, "mm", "fault"),
        "spall_depth_mm": ("fault.spall.depth", 1e-3, "mm", "fault"),
        "spall_position_mm": ("fault.spall.position", 1e-3, "mm", "fault"),
        "spall_tooth": ("fault.spall.tooth", 1.0, "", "fault"),
        "spall_position_reference": ("fault.spall.position_reference", 1.0, "", "fault"),
        "spall_model": ("fault.spall.model", 1.0, "", "fault"),
        "spall_gear": ("fault.spall.gear", 1.0, "", "fault"),
        "crack_angle_deg": ("fault.crack.angle_deg", 1.0, "deg", "fault"),
        "crack_initial_angle_deg": ("fault.crack.initial_angle_deg", 1.0, "deg", "fault"),
        "crack_whirl_model": ("fault.crack.whirl_model", 1.0, "", "fault"),
        "tooth_crack_gear": ("fault.tooth_crack.gear", 1.0, "", "fault"),
        "tooth_crack_tooth": ("fault.tooth_crack.tooth", 1.0, "", "fault"),
        "tooth_crack_depth_mm": ("fault.tooth_crack.depth", 1e-3, "mm", "fault"),
        "tooth_crack_angle_deg": ("fault.tooth_crack.angle_deg", 1.0, "deg", "fault"),
        "tooth_chip_gear": ("fault.tooth_chip.gear", 1.0, "", "fault"),
        "tooth_chip_tooth": ("fault.tooth_chip.tooth", 1.0, "", "fault"),
        "tooth_chip_mm": ("fault.tooth_chip.chip", 1e-3, "mm", "fault"),
        "missing_tooth_gear": ("fault.missing_tooth.gear", 1.0, "", "fault"),
        "missing_tooth_tooth": ("fault.missing_tooth.tooth", 1.0, "", "fault"),
        "bearing_defect": ("fault.bearing.kind", 1.0, "", "fault"),
        "bearing_defect_bearing": ("fault.bearing.bearing", 1.0, "", "fault"),
        "bearing_defect_width_mm": ("fault.bearing.width", 1e-3, "mm", "fault"),
        "bearing_defect_depth_mm": ("fault.bearing.depth", 1e-3, "mm", "fault"),
        "bearing_defect_angle_deg": ("fault.bearing.angle_deg", 1.0, "deg", "fault"),
        "bearing_defect_slip": ("fault.bearing.slip", 1.0, "", "fault"),
        "noise_std": ("signal.noise_std", 1.0, "m/s^2", "signal"),
    }
    got = {n: (p.config_path, p.scale, p.unit, p.kind) for n, p in LIVE_PARAMETERS.items()}
    assert got == expected
    # ranges from the config's limits, in the parameter's unit
    assert LIVE_PARAMETERS["spall_length_mm"].limit().high == pytest.approx(20.0)
    assert LIVE_PARAMETERS["spall_tooth"].limit(GearboxConfig()).high == 24


@dataclass(frozen=True)
class CageWear:
    """A fault of the shape h/bearings adds (a plain text ``kind``, checked by its
    validate), with a listed choice and a switch besides."""

    kind: str = "none"
    race: str = _choice("outer", ("outer", "inner"))
    bearing: int = _limit(1, 1, 2, "", integer=True)
    width: float = _limit(0.0, 0.0, 0.01, "m", doc="defect width")
    angle_deg: float = _limit(0.0, -180.0, 180.0, "deg")
    seeded: bool = _switch(False)

    @property
    def active(self) -> bool:
        return self.kind != "none" and self.width > 0


_Defect = CageWear


def _config_type_with_defect() -> type:
    faults = dataclasses.make_dataclass(
        "FaultsWithDefect",
        [("cage_wear", _Defect, dataclasses.field(default=_Defect()))],
        bases=(FaultConfig,), frozen=True,
    )  # fmt: skip
    return dataclasses.make_dataclass(
        "ConfigWithDefect", [("fault", faults, dataclasses.field(default=faults()))],
        bases=(GearboxConfig,), frozen=True,
    )  # fmt: skip


def test_a_new_fault_dataclass_becomes_live_parameters_with_no_other_edit():
    registry = build_registry(_config_type_with_defect())
    new = {n: p for n, p in registry.items() if n not in LIVE_PARAMETERS}
    # named after the dataclass (CageWear), its kind after the fault itself
    assert list(new) == [
        "cage_wear", "cage_wear_race", "cage_wear_bearing",
        "cage_wear_width_mm", "cage_wear_angle_deg", "cage_wear_seeded",
    ]  # fmt: skip
    assert new["cage_wear"].value_type is str and new["cage_wear"].choices == ()
    assert new["cage_wear_race"].choices == ("outer", "inner")
    assert new["cage_wear_bearing"].integer
    width = new["cage_wear_width_mm"]
    assert (width.scale, width.unit, width.description) == (1e-3, "mm", "defect width")
    assert width.limit().high == pytest.approx(10.0)
    assert new["cage_wear_seeded"].value_type is bool
    assert all(p.kind == "fault" and p.fault == "cage_wear" for p in new.values())


def test_a_config_field_without_type_and_range_is_refused():
    @dataclass(frozen=True)
    class Untyped:
        size: float = 1.0

        @property
        def active(self) -> bool:
            return False

    faults = dataclasses.make_dataclass(
        "F", [("untyped", Untyped, dataclasses.field(default=Untyped()))], bases=(FaultConfig,),
        frozen=True,
    )  # fmt: skip
    config = dataclasses.make_dataclass(
        "C", [("fault", faults, dataclasses.field(default=faults()))], bases=(GearboxConfig,),
        frozen=True,
    )  # fmt: skip
    with pytest.raises(TypeError, match="fault.untyped.size has no _limit"):
        build_registry(config)


def test_choice_and_switch_fields_are_validated():
    config_type = _config_type_with_defect()
    faults_type = type(config_type().fault)
    for defect, message in (
        (_Defect(race="sideways"), "fault.cage_wear.race = 'sideways' is not allowed: "
         "allowed values are outer, inner"),
        (_Defect(seeded=1), "fault.cage_wear.seeded = 1 has the wrong type: expected "
         "true or false"),
    ):  # fmt: skip
        config = config_type(fault=faults_type(cage_wear=defect))
        with pytest.raises(ConfigError) as error:
            validate(config)
        assert str(error.value) == message


def test_every_live_parameter_is_a_cli_flag_a_node_parameter_and_a_sweep_key():
    parser = argparse.ArgumentParser()
    add_model_options(parser)
    flags = {a.option_strings[0] for a in parser._actions if a.option_strings}
    assert {"--" + n.replace("_", "-") for n in LIVE_PARAMETERS} <= flags
    args = parser.parse_args(["--spall-width-mm", "10", "--load-nm", "30", "--crack-angle-deg",
                              "45", "--spall-tooth", "3"])  # fmt: skip
    config = config_from_args(args)
    # the paper's length and depth fill in what the command line left out
    assert config.fault.spall.width == pytest.approx(10e-3)
    assert config.fault.spall.length == pytest.approx(2e-3)
    assert config.fault.spall.tooth == 3
    assert config.operating.load_torque == 30.0
    assert config.fault.crack.angle_deg == 45.0
    with pytest.raises(ConfigError, match=r"spall_tooth = 30 is out of range: allowed 0 <= "
                       r"value <= 24"):  # fmt: skip
        config_from_args(parser.parse_args(["--spall-tooth", "30"]))

    names = {p.name for p in model_parameters(GearboxConfig())}
    assert set(LIVE_PARAMETERS) <= names
    width = next(p for p in model_parameters(GearboxConfig()) if p.name == "spall_width_mm")
    assert (width.low, width.high) == (0.0, 50.0)  # the contact width of the paper's pair

    cases = grid_cases({"spall_tooth": [0, 3], "crack_angle_deg": [0, 30]})
    assert [c.values for c in cases][1] == {"spall_tooth": 0, "crack_angle_deg": 30.0}


def test_an_operating_point_change_keeps_the_fault_id_and_is_published_on_its_own():
    session = SimulationSession(
        GearboxConfig(), options=SessionOptions(chunk_duration=0.005, warmup=0.0, fault_period=0.0)
    )
    first = session.step()
    assert [p.topic for p in first[:2]] == [TOPIC_FAULT, TOPIC_OPERATING]
    fault_before = first[0].fields
    session.request({"speed_rpm": 1200.0, "load_torque_nm": 30.0, "noise_std": 0.1})
    pubs = {p.topic: p for p in session.step()}
    chunk = pubs["gearbox/accel"].fields
    assert chunk["fault_id"] == 0
    # the fault state is the same state: same id and content (its repeats stay identical)
    assert pubs[TOPIC_FAULT].fields["id"] == 0
    assert pubs[TOPIC_FAULT].fields["pinion_speed"] == fault_before["pinion_speed"]
    operating = pubs[TOPIC_OPERATING].fields
    assert operating["effective_sample_index"] == chunk["first_sample_index"] > 0
    assert operating["pinion_speed"] == pytest.approx(1200.0 * 2 * 3.141592653589793 / 60)
    assert operating["load_torque"] == 30.0
    values = {v["name"]: v["value"] for v in operating["values"]}
    assert values == {"operating.speed_rpm": 1200.0, "operating.load_torque": 30.0,
                      "signal.noise_std": 0.1}  # fmt: skip

    session.request({"spall_length_mm": 2.0, "spall_width_mm": 20.0, "spall_depth_mm": 1.0})
    pubs = {p.topic: p for p in session.step()}
    assert pubs["gearbox/accel"].fields["fault_id"] == 1
    state = pubs[TOPIC_FAULT].fields
    assert state["id"] == 1
    faults = {v["name"]: (v["value"], v["unit"]) for v in state["faults"]}
    assert faults["spall.width"] == (pytest.approx(0.02), "m")
    assert faults["crack.angle_deg"] == (0.0, "deg")
    assert set(faults) == {p.config_path.removeprefix("fault.")
                           for p in LIVE_PARAMETERS.values() if p.kind == "fault"}  # fmt: skip


def test_a_bag_labels_each_sample_with_its_operating_point_and_fault(tmp_path):
    from gearbox_sim_ros.dataset import open_bag
    from gearbox_sim_ros.recording.generate import generate_bag
    from gearbox_sim_ros.scenario import load_scenario

    text = ("- at: 0.1\n  set: {speed_rpm: 1200}\n"
            "- at: 0.2\n  set: {spall_length_mm: 2, spall_width_mm: 20, spall_depth_mm: 1}\n")
    config = GearboxConfig()
    generate_bag(tmp_path / "bag", config, 0.3, start_ns=0,
                 scenario=load_scenario(text, config=config), scenario_text=text)  # fmt: skip
    ds = open_bag(tmp_path / "bag")
    fs = 51200
    speed = ds.pinion_speed.values
    assert speed[: fs // 10] == pytest.approx(1500 * 2 * np.pi / 60)
    assert speed[fs // 10 :] == pytest.approx(1200 * 2 * np.pi / 60)
    # the speed change at 0.1 s is no new fault state; the spall at 0.2 s is
    fault_id = ds.fault_id.values
    assert (fault_id[: fs // 5] == 0).all() and (fault_id[fs // 5 :] == 1).all()
    assert ds.fault_state_label.values.tolist() == ["healthy", "spall 2.0x20.0x1.0mm@tooth0"]
    assert ds.fault_type.values[-1] == 1
