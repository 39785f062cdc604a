"""The elements the model is assembled from; each module holds one law.

- :mod:`.spring_damper`: linear spring-damper (housing on ground, sensor on housing)
- :mod:`.ball_bearing`: Hertzian ball bearing with clearance and a turning cage
- :mod:`.gear_mesh`: spur mesh with a stiffness table and contact loss
- :mod:`.cracked_shaft`: shaft as a spring-damper, with a breathing crack
- :mod:`.drive`: motor (speed-torque slope) and brake torques

Gravity and the sensors are part of the description (:mod:`..description`).
"""

from .ball_bearing import BallBearing
from .cracked_shaft import CrackedShaft
from .drive import Brake, Motor
from .gear_mesh import GearMesh
from .spring_damper import SpringDamper

__all__ = ["BallBearing", "Brake", "CrackedShaft", "GearMesh", "Motor", "SpringDamper"]
