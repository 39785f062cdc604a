"""Coordinate frames of the simulated gearbox and its static transforms (no ROS).

Frame names start with a prefix, by default derived from the node's namespace
(``gearbox`` in ``/``, ``line1/gearbox`` in ``/line1``), so two simulators in
two namespaces never share a frame. The root frame is the prefix itself; the
others hang from it and do not move (the model's displacements are microns):

============================  =================================================
frame                         where (in the root frame)
============================  =================================================
``<prefix>``                  the gearbox: origin on the pinion shaft's axis in
                              the gears' mid-face plane; x up (the model's X,
                              against gravity), y along the line of centres
                              towards the gear shaft (the model's Y), z = x × y
                              along the shafts
``<prefix>/shaft1``           the pinion shaft's axis (origin)
``<prefix>/shaft2``           the gear shaft's axis: y = centre distance
``<prefix>/pinion``           the pinion, on shaft 1 (frame of mesh and tacho)
``<prefix>/gear``             the driven gear, on shaft 2
``<prefix>/sensor1``, ``2``   the accelerometer on housing j, over shaft j's
                              bearing: z = half the shaft span (the gear sits at
                              mid-span), x = the bearing's pitch radius plus a
                              ball diameter (the outside of its outer race)
============================  =================================================

Every frame has the root's orientation, so a channel ``sensor1_x`` is the
acceleration along ``<prefix>/sensor1``'s x axis. The model has no housing
geometry: the sensor positions place the sensors for display (Foxglove's 3D
view), they enter no equation.
"""

from __future__ import annotations

from dataclasses import dataclass

from .model.config import GearboxConfig
from .model.geometry import GearPairGeometry
from .stream import Publication

TOPIC_TF_STATIC = "/tf_static"
TF_MESSAGE = "tf2_msgs/msg/TFMessage"
TRANSFORM_STAMPED = "geometry_msgs/msg/TransformStamped"
DEFAULT_FRAME_ROOT = "gearbox"


def namespace_frame_prefix(namespace: str, root: str = DEFAULT_FRAME_ROOT) -> str:
    """``gearbox`` in the namespace ``/``, ``line1/gearbox`` in ``/line1`` (tf has no leading /)."""
    ns = namespace.strip("/")
    return f"{ns}/{root}" if ns else root


@dataclass(frozen=True)
class StaticFrame:
    """One static transform: ``child`` at ``translation`` (m) in ``parent``, same orientation."""

    parent: str
    child: str
    translation: tuple[float, float, float]


def static_frames(config: GearboxConfig, frame_prefix: str) -> list[StaticFrame]:
    """The frames of the table in the module docstring, from ``config``'s geometry."""
    centre = GearPairGeometry.from_config(config.gears).centre_distance
    sensor_x = config.bearing.pitch_diameter / 2 + config.bearing.ball_diameter
    sensor_z = config.shaft.span / 2
    p = frame_prefix
    return [
        StaticFrame(p, f"{p}/shaft1", (0.0, 0.0, 0.0)),
        StaticFrame(p, f"{p}/shaft2", (0.0, centre, 0.0)),
        StaticFrame(p, f"{p}/pinion", (0.0, 0.0, 0.0)),
        StaticFrame(p, f"{p}/gear", (0.0, centre, 0.0)),
        StaticFrame(p, f"{p}/sensor1", (sensor_x, 0.0, sensor_z)),
        StaticFrame(p, f"{p}/sensor2", (sensor_x, centre, sensor_z)),
    ]


def tf_static_publication(config: GearboxConfig, stamp_ns: int, frame_prefix: str) -> Publication:
    """The ``/tf_static`` message (``tf2_msgs/TFMessage``) of :func:`static_frames`.

    Nested messages are field dicts with their type under ``"_type"``.
    """
    transforms = [
        {
            "_type": TRANSFORM_STAMPED,
            "header": {"stamp_ns": int(stamp_ns), "frame_id": f.parent},
            "child_frame_id": f.child,
            "transform": {
                "_type": "geometry_msgs/msg/Transform",
                "translation": {
                    "_type": "geometry_msgs/msg/Vector3",
                    **dict(zip("xyz", map(float, f.translation), strict=True)),
                },
                "rotation": {  # the root's orientation
                    "_type": "geometry_msgs/msg/Quaternion",
                    **dict(zip("xyzw", (0.0, 0.0, 0.0, 1.0), strict=True)),
                },
            },
        }
        for f in static_frames(config, frame_prefix)
    ]
    return Publication(TOPIC_TF_STATIC, TF_MESSAGE, int(stamp_ns), {"transforms": transforms})
