# The paper's test rig (Table IV, section VI; shared/docs/physics.md s.8, s.11):
# two stages on three shafts, built from the same elements as config/gearbox.yaml
# (gearbox_sim_ros/model/drivetrain.py), no new integrator code.
#
#   motor 1200 rpm -> shaft 1 =23/39= shaft 2 (707.69 rpm) =25/53= shaft 3 <- brake
#
# Mesh lines: 460 Hz (stage 1), 294.87 Hz (stage 2, the studied pair); shafts
# 20, 11.79 and 5.56 Hz. "paper" = the 2023 paper; every other value names its
# source. Everything not listed takes the value of config/gearbox.yaml (the
# model defaults): material, bearings (6205 on every shaft, as the paper says),
# shafts, housings, sensors, signal.

gears:                        # the studied pair, 25/53 on shafts 2 and 3: paper Table I
  pinion:
    teeth: 25
    face_width: 0.060
    inertia: 1.37e-3          # kg m^2, paper Table I
    mass: 1.56                # kg, paper Table I
    bore_radius: 0.0125       # as config/gearbox.yaml
  gear:
    teeth: 53
    face_width: 0.050
    inertia: 2.31e-2
    mass: 5.85
    bore_radius: 0.0125
  module: 0.003

upstream_stages:              # motor side first
  - pinion:                   # 23 teeth: paper Table IV
      teeth: 23
      face_width: 0.030       # not in the paper: chosen, half the studied pinion's 60 mm
      mass: 0.765             # solid steel disc, pitch diameter 69 mm, 30 mm wide, 25 mm bore
      inertia: 5.15e-4        # (1/2) m (r^2 + r_bore^2) of that disc, kg m^2
      bore_radius: 0.0125     # the 6205's 25 mm bore, as every shaft here
    gear:                     # 39 teeth: paper Table IV
      teeth: 39
      face_width: 0.030       # not in the paper: as its pinion
      mass: 2.416             # solid steel disc, pitch diameter 117 mm, 30 mm wide, 25 mm bore
      inertia: 4.323e-3       # (1/2) m (r^2 + r_bore^2), kg m^2
      bore_radius: 0.0125
    module: 0.003             # not in the paper: chosen equal to the studied pair's
    pressure_angle_deg: 20.0  # not in the paper: standard (ISO 53), as the studied pair
    mesh_damping_ratio: 0.07  # as the studied pair (physics.md s.5)

operating:
  speed_rpm: 1200.0           # motor on shaft 1, paper Table IV
  # paper section VI: "20 N m" of brake torque (elsewhere 60 N m at 900 rpm: the
  # paper contradicts itself) without saying on which shaft; read here as the
  # motor torque on shaft 1 (operating.load_torque, as in config/gearbox.yaml),
  # so the studied pinion carries 33.9 N m and the brake on shaft 3 71.9 N m
  load_torque: 20.0

fault:                        # healthy; the experiment's faults (paper Table IV, Fig 13):
  spall:                      # 2 x 10 x 1 mm on the second pair's gear (53 teeth, shaft 3):
    length: 0.0               # length 0.002, width 0.010, depth 0.001 with gear: gear (the
    width: 0.0                # report's rig_spall_gear case; its tooth is then 0..52).
    depth: 0.0                # Left at pinion here, the default of every spall, so that
    gear: pinion              # sizes given alone (CLI, node) land where they do elsewhere
  crack:
    angle_deg: 0.0            # 60 deg in the experiment; here on the studied pinion's shaft (2)
