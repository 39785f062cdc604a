"""The gearbox physics. Imports numpy, scipy and numba, nothing of ROS.

Public interface::

    config = load_config("config/gearbox.yaml")   # or GearboxConfig() for the paper's gearbox
    sim = GearboxSimulator(config)
    chunk = sim.advance(5120)                      # next 0.1 s at 51.2 kHz
    sim.update(spall=SpallFault(length=2e-3, width=20e-3, depth=1e-3))  # from the next chunk
    table = mesh_stiffness_table(config)          # stiffness over one pinion revolution
    freqs = characteristic_frequencies(config)    # Hz
    state = sim.checkpoint(); ...; sim.restore(state)   # exact checkpoint / restore
    sim.description                                # the model as bodies, elements, sensors

How the model is assembled (description -> generated kernel): see
``docs/architecture.md`` in the repository and :mod:`.assemble`.
"""

from . import bearings, elements
from .bodies import Body, DofLayout
from .config import (
    ConfigError,
    CrackFault,
    GearboxConfig,
    OperatingPoint,
    SpallFault,
    config_from_dict,
    load_config,
)
from .description import ModelDescription, Phase, Sensor, Tacho
from .drivetrain import describe
from .geometry import GearPairGeometry, characteristic_frequencies
from .simulator import (
    ACCEL_CHANNELS,
    MESH_CHANNELS,
    GearboxSimulator,
    SimulationChunk,
    SimulatorState,
    concatenate_chunks,
    fault_response,
)
from .stiffness import MeshStiffness, StiffnessTable, mesh_stiffness_table

__all__ = [
    "bearings",
    "elements",
    "Body",
    "DofLayout",
    "ModelDescription",
    "Phase",
    "Sensor",
    "Tacho",
    "SimulatorState",
    "describe",
    "fault_response",
    "ACCEL_CHANNELS",
    "MESH_CHANNELS",
    "ConfigError",
    "CrackFault",
    "GearboxConfig",
    "GearPairGeometry",
    "GearboxSimulator",
    "MeshStiffness",
    "OperatingPoint",
    "SimulationChunk",
    "SpallFault",
    "StiffnessTable",
    "characteristic_frequencies",
    "concatenate_chunks",
    "config_from_dict",
    "load_config",
    "mesh_stiffness_table",
]
