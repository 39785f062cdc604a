"""A gear train as a description: the paper's gearbox and the test rig, from one builder.

``config.upstream_stages`` (motor side first) followed by ``config.gears`` (the
studied pair) make a chain of stages on ``stages + 1`` shafts::

    motor -> shaft 1 =stage 1= shaft 2 =stage 2= ... shaft S+1 <- brake

Per shaft: one turning body (the gears on it, lumped: masses and inertias
added; a rigid shaft between two gears on the same shaft), the shaft as a
spring-damper to its inner race, a ball bearing to its housing, the housing on
the ground. The two shafts of the studied pair carry the sensor resonators
(``sensor1`` on its pinion's housing, ``sensor2`` on its gear's). The spall is on
a tooth of the studied pair (its pinion or its gear, ``fault.spall.gear``); the
crack on the studied pinion's shaft. With no
upstream stage this is exactly the paper's 18-DOF model (physics.md section 6).

Speeds follow the nominal kinematics from the motor speed ``operating.speed_rpm``
on shaft 1: ``omega_{j+1} = omega_j z_pinion / z_gear``, each shaft turning the
other way from the one before. The motor torque is ``operating.load_torque``;
the brake on the last shaft takes ``T_1 prod(r_b,gear / r_b,pinion)`` (no losses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .bodies import Body
from .config import GearboxConfig, GearPairConfig, OperatingPoint
from .description import GRAVITY, ModelDescription, Phase, Sensor, Tacho
from .elements import BallBearing, Brake, CrackedShaft, GearMesh, Motor, SpringDamper
from .elements.ball_bearing import (
    SLIP_TABLE_TURNS,
    BearingDefectGeometry,
    cage_ratio,
    slip_walk,
)
from .elements.drive import brake_smoothing_speed
from .geometry import GearPairGeometry
from .manufacturing import ToothErrors, gear_train_tooth_errors
from .shaft import CrackStiffness, shaft_bending_stiffness
from .stiffness import MeshStiffness
from .tooth_contact import tooth_contact

#: motor speed-torque slope: brings the rigid-body rotation to rest in about
#: this time constant (s); any stiff speed-controlled drive would do
SPEED_TIME_CONSTANT = 0.05

ACCEL_CHANNELS = ("sensor1_x", "sensor1_y", "sensor2_x", "sensor2_y")


@dataclass(frozen=True)
class Train:
    """Kinematics of the chain: per stage its pair and geometry, per shaft its speed."""

    stages: tuple[GearPairConfig, ...]
    geometries: tuple[GearPairGeometry, ...]
    speeds: tuple[float, ...]  # rad/s of each shaft
    senses: tuple[float, ...]  # +1 / -1 per shaft

    @classmethod
    def from_config(cls, config: GearboxConfig) -> Train:
        stages = (*config.upstream_stages, config.gears)
        geometries = tuple(GearPairGeometry.from_config(s) for s in stages)
        speeds = [config.operating.pinion_speed]
        senses = [1.0]
        for s in stages:
            speeds.append(speeds[-1] * s.pinion.teeth / s.gear.teeth)
            senses.append(-senses[-1])
        return cls(stages, geometries, tuple(speeds), tuple(senses))

    @property
    def studied(self) -> int:
        """Index of the studied stage (the last)."""
        return len(self.stages) - 1

    def shaft_bodies(self) -> list[str]:
        if len(self.stages) == 1:
            return ["pinion", "gear"]
        return [f"shaft{j + 1}" for j in range(len(self.stages) + 1)]


def studied_pinion_torque(config: GearboxConfig) -> float:
    """Torque (N m) on the studied pinion: the motor torque through the upstream stages."""
    torque = config.operating.load_torque
    for stage in config.upstream_stages:
        geometry = GearPairGeometry.from_config(stage)
        torque = torque * geometry.base_radius2 / geometry.base_radius1
    return torque


def ball_spin_ratio(ball_diameter: float, pitch_diameter: float, contact_angle_deg: float
                    ) -> float:  # fmt: skip
    """Ball spin (relative to the cage) over shaft speed, outer race fixed:
    ``(D / 2d) (1 - ((d/D) cos(contact angle))^2)`` (BSF, Harris & Kotzalas 2007)."""
    q = ball_diameter / pitch_diameter * math.cos(math.radians(contact_angle_deg))
    return 0.5 * pitch_diameter / ball_diameter * (1.0 - q * q)


def load_zone_angles(config: GearboxConfig, train: Train, shaft_masses: list[float],
                     elements: list) -> list[float]:  # fmt: skip
    """Direction (rad, in the x-y frame) of each bearing's static load on its outer
    race, the centre of its load zone: the static mesh forces on its shaft
    (``T / r_b1`` of each stage along its line of action, on the driver ``+n``, on
    the driven ``-n``) plus the weight of the shaft's body and inner race."""
    forces = [[-(m + config.support.inner_race_mass) * GRAVITY, 0.0] for m in shaft_masses]
    torque = config.operating.load_torque
    meshes = [e for e in elements if isinstance(e, GearMesh)]
    for j, (geo, mesh) in enumerate(zip(train.geometries, meshes, strict=True)):
        force = torque / geo.base_radius1
        nx, ny = mesh.line_of_action
        forces[j][0] += force * nx
        forces[j][1] += force * ny
        forces[j + 1][0] -= force * nx
        forces[j + 1][1] -= force * ny
        torque = torque * geo.base_radius2 / geo.base_radius1
    return [math.atan2(fy, fx) for fx, fy in forces]


def mesh_models(config: GearboxConfig) -> list[MeshStiffness]:
    """The stiffness model of each stage (cached per pair and material)."""
    return [MeshStiffness.from_pair(s, config.material) for s in (*config.upstream_stages,
                                                                   config.gears)]  # fmt: skip


def describe_config(
    config: GearboxConfig, tooth_errors: ToothErrors | None = None
) -> ModelDescription:
    """The description of ``config`` (see :func:`describe`), before any simulator exists."""
    return describe(config, tooth_errors)


def describe(config: GearboxConfig, tooth_errors: ToothErrors | None = None) -> ModelDescription:
    """The description of ``config``'s gear train.

    The studied pair carries ``config.fault.spall`` (on the member it names). Every
    pair carries its manufacturing errors: the configuration's
    (:func:`.manufacturing.gear_train_tooth_errors`: drawn within ISO 1328
    from ``config.manufacturing``, or ideal), the studied pair's replaced by
    ``tooth_errors`` when given. Each mesh's per-tooth data come from
    :func:`.tooth_contact.tooth_contact` at its nominal mesh force.
    """
    train = Train.from_config(config)
    errors = list(gear_train_tooth_errors(config))
    if tooth_errors is not None:
        errors[-1] = tooth_errors
    names = train.shaft_bodies()
    n_shafts = len(names)
    stages = train.stages
    studied = train.studied
    sup, br = config.support, config.bearing

    # --- bodies: the turning ones first, then per shaft race, housing, sensor
    bodies = []
    for j, name in enumerate(names):
        on_shaft = ([stages[j - 1].gear] if j > 0 else []) + (
            [stages[j].pinion] if j < len(stages) else []
        )
        bodies.append(Body(name, sum(g.mass for g in on_shaft), sum(g.inertia for g in on_shaft),
                           train.senses[j], train.speeds[j]))  # fmt: skip
    sensor_of = {studied: "sensor1", studied + 1: "sensor2"}
    for j in range(n_shafts):
        n = j + 1
        bodies.append(Body(f"race{n}", sup.inner_race_mass))
        bodies.append(Body(f"housing{n}", sup.housing_mass))
        if j in sensor_of:
            bodies.append(Body(sensor_of[j], sup.resonator_mass))

    # --- nominal phases: each driving shaft, then each cage; then, for the
    # bearings' local defects, the last shaft, each bearing's ball spin
    # (relative to its cage) and its slip walk
    ratio = cage_ratio(br.ball_diameter, br.pitch_diameter, br.contact_angle_deg)
    spin = ball_spin_ratio(br.ball_diameter, br.pitch_diameter, br.contact_angle_deg)
    # every shaft's (the driven gear of each mesh tracks its own teeth)
    phases = [Phase(f"shaft{j + 1}", train.speeds[j]) for j in range(n_shafts)]
    phases += [Phase(f"cage{j + 1}", train.speeds[j] * ratio) for j in range(n_shafts)]
    phases += [Phase(f"spin{j + 1}", train.speeds[j] * spin) for j in range(n_shafts)]
    phases += [Phase(f"slip{j + 1}", train.speeds[j] * ratio / SLIP_TABLE_TURNS)
               for j in range(n_shafts)]  # fmt: skip

    # --- elements
    elements: list = []
    crack = CrackStiffness.from_config(
        config, train.geometries[studied].base_radius1, studied_pinion_torque(config)
    )
    models = mesh_models(config)
    torque = config.operating.load_torque
    for j, (pair, geo) in enumerate(zip(stages, train.geometries, strict=True)):
        j1, j2 = pair.pinion.inertia, pair.gear.inertia
        rb1, rb2 = geo.base_radius1, geo.base_radius2
        m_equiv = j1 * j2 / (j1 * rb2**2 + j2 * rb1**2)
        healthy_mean = models[j].table(None).mean
        contact = tooth_contact(
            models[j], torque / rb1, config.fault.spall if j == studied else None, errors[j],
            faults=config.fault if j == studied else None,
        )  # fmt: skip
        torque = torque * rb2 / rb1
        sense = train.senses[j]
        alpha = pair.pressure_angle
        elements.append(GearMesh(
            name="mesh" if len(stages) == 1 else f"mesh{j + 1}",
            driver=names[j], driven=names[j + 1], phase=f"shaft{j + 1}",
            driven_phase=f"shaft{j + 2}", base_radius_driver=rb1, base_radius_driven=rb2,
            line_of_action=(math.cos(alpha), -sense * math.sin(alpha)), sense=sense,
            damping=2.0 * pair.mesh_damping_ratio * math.sqrt(healthy_mean * m_equiv),
            mean_stiffness=healthy_mean, contact=contact,
            whirl=crack.whirl_amplitude if j == studied else 0.0,
            whirl_angle=crack.initial_angle if j == studied else 0.0,
            phase_speed=train.speeds[j], channels=j == studied, backlash=pair.backlash,
        ))  # fmt: skip
    k_shaft = shaft_bending_stiffness(
        config.material.youngs_modulus, config.shaft.diameter, config.shaft.span
    )
    for j, name in enumerate(names):
        n = j + 1
        if j == studied:
            elements.append(CrackedShaft(
                f"shaft{n}", name, f"race{n}", f"shaft{n}", crack.shaft_stiffness,
                config.shaft.damping, crack.delta_kx, crack.delta_ky, crack.initial_angle,
            ))  # fmt: skip
        else:
            elements.append(SpringDamper(f"shaft{n}", name, f"race{n}", k_shaft,
                                         config.shaft.damping, guarded=True))  # fmt: skip
    # what each bearing may carry at most, for the linearisation that sets the
    # step: the largest accepted torque's mesh force (so the step does not depend
    # on the live load) plus the weight of its shaft's body and race
    max_torque = OperatingPoint.__dataclass_fields__["load_torque"].metadata["limit"].high
    mesh_bound = []
    for geo in train.geometries:
        mesh_bound.append(max_torque / geo.base_radius1)
        max_torque = max_torque * geo.base_radius2 / geo.base_radius1
    zones = load_zone_angles(config, train, [b.mass for b in bodies[:n_shafts]], elements)
    defect = config.fault.bearing
    for j in range(n_shafts):
        n = j + 1
        meshes_here = [mesh_bound[i] for i in (j - 1, j) if 0 <= i < len(stages)]
        weight = (bodies[j].mass + sup.inner_race_mass) * GRAVITY
        here = BearingDefectGeometry()
        if defect.active and defect.bearing == n:
            here = BearingDefectGeometry(
                defect.kind, defect.width, defect.depth,
                zones[j] + math.radians(defect.angle_deg), defect.slip,
            )  # fmt: skip
        elements.append(BallBearing(
            f"bearing{n}", f"race{n}", f"housing{n}", f"cage{n}", br.balls,
            br.contact_stiffness, br.contact_damping, br.radial_clearance,
            radial_load_bound=sum(meshes_here) + weight,
            shaft_phase=f"shaft{n}", spin_phase=f"spin{n}", slip_phase=f"slip{n}",
            ball_diameter=br.ball_diameter, pitch_diameter=br.pitch_diameter, defect=here,
            slip_table=slip_walk(br.balls, np.random.default_rng((config.signal.seed, 11, n))),
        ))  # fmt: skip
    for j in range(n_shafts):
        n = j + 1
        elements.append(SpringDamper(f"foundation{n}", f"housing{n}", None,
                                     sup.housing_stiffness, sup.housing_damping))  # fmt: skip
    for j, sensor in sorted(sensor_of.items()):
        elements.append(SpringDamper(f"{sensor}_mount", sensor, f"housing{j + 1}",
                                     sup.resonator_stiffness, sup.resonator_damping))  # fmt: skip
    omega0 = train.speeds[0]
    j_rigid = sum((b.inertia or 0.0) * (w / omega0) ** 2
                  for b, w in zip(bodies[:n_shafts], train.speeds, strict=True))  # fmt: skip
    t1 = config.operating.load_torque
    t_out = t1
    for geo in train.geometries:
        t_out = t_out * geo.base_radius2 / geo.base_radius1  # = T1 z2/z1 per stage (eqs 13-18)
    elements.append(Motor("motor", names[0], t1, j_rigid / SPEED_TIME_CONSTANT, train.senses[0],
                          j_rigid, omega0))  # fmt: skip
    # the brake takes the configured load at the configured speed: its friction torque
    # T_c with T_c tanh(omega / omega_eps) = T_out (T_c = T_out exactly above ~19
    # omega_eps, i.e. above ~7 rpm of the paper's pinion; slightly more below)
    brake_inertia = bodies[n_shafts - 1].inertia
    assert brake_inertia is not None  # a shaft body always has one
    smoothing = brake_smoothing_speed(t_out, brake_inertia)
    friction = t_out / math.tanh(train.speeds[-1] / smoothing)
    elements.append(Brake("brake", names[-1], friction, train.senses[-1], train.speeds[-1],
                          smoothing))  # fmt: skip

    sensors = tuple(
        Sensor(f"{s}_{q}", s, q) for _, s in sorted(sensor_of.items()) for q in ("x", "y")
    )
    return ModelDescription(
        name="paper gearbox" if len(stages) == 1 else f"{len(stages)}-stage gear train",
        bodies=tuple(bodies), phases=tuple(phases), elements=tuple(elements),
        sensors=sensors,
        tacho=Tacho(f"shaft{studied + 1}", names[studied], train.senses[studied]),
        tooth_errors=tuple(errors),
        # Lawson's scheme solves the resonators' mounts exactly (numerics.py)
        exact=tuple(f"{s}_mount" for _, s in sorted(sensor_of.items()))
        if config.numerics.scheme == "lawson" else (),
    )  # fmt: skip
