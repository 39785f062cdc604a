# The paper's gearbox: the default model configuration of gearbox_sim_ros.
#
# SI units unless the name carries the unit (speed_rpm, *_deg).
# "paper" = An Improved Coupled Dynamic Modelling for Exploring Gearbox
# Vibrations Considering Local Defects (2023); every other value names its source.
# The same values are the defaults of gearbox_sim_ros/model/config.py; a test
# checks that this file and the defaults agree.

gears:
  pinion:
    teeth: 25                 # paper Table I
    face_width: 0.060         # paper Table I
    inertia: 1.37e-3          # kg m^2, paper Table I
    mass: 1.56                # kg, paper Table I
    bore_radius: 0.0125       # not in the paper: a 25 mm shaft (6205 bore); physics.md s.1
  gear:
    teeth: 53                 # paper Table I
    face_width: 0.050         # paper Table I (the contact width b)
    inertia: 2.31e-2          # kg m^2, paper Table I
    mass: 5.85                # kg, paper Table I
    bore_radius: 0.0125       # not in the paper: as the pinion's
  module: 0.003               # paper Table I
  pressure_angle_deg: 20.0    # paper Table I
  addendum_coefficient: 1.0   # standard full-depth teeth (ISO 53), not in the paper
  dedendum_coefficient: 1.25  # standard full-depth teeth (ISO 53), not in the paper
  mesh_damping_ratio: 0.07    # typical value, physics.md s.5 (c_m = 2 zeta sqrt(k m_e))
  backlash: 1.39e-4           # normal backlash (m), ISO/TR 10064-2 minimum for a = 117 mm, m = 3 mm; not in the paper
  rack_tip_radius_coefficient: 0.38  # tip round of the generating rack, ISO 53 profile A
  fillet_root_angle: fillet_end     # theta_f at the real fillet's ends (Sainsot 2004); no_fillet: lower bound

material:                     # steel, not in the paper (physics.md s.1)
  youngs_modulus: 206.8e+9
  poisson_ratio: 0.3
  density: 7850.0

shaft:                        # not in the paper (physics.md s.4): chosen values
  diameter: 0.025             # the 6205 bearing's bore
  span: 0.1                   # bearing-to-bearing, gear at mid-span; K_s = 48EI/l^3 = 1.9e8 N/m
  damping: 1000.0             # N s/m, light structural damping (assumed)

bearing:                      # SKF 6205 deep-groove ball bearing (paper Table II is missing)
  balls: 9                    # 6205 catalogue geometry
  ball_diameter: 7.94e-3      # 6205 catalogue geometry
  pitch_diameter: 39.04e-3    # 6205 catalogue geometry
  contact_angle_deg: 0.0      # radial deep-groove bearing
  radial_clearance: 10.0e-6   # CN clearance of a 25 mm bore: 5-20 um (ISO 5753)
  contact_stiffness: 9.25e+9   # N/m^1.5, Harris with groove curvature 0.52 (physics.md s.5)
  contact_damping: 200.0      # N s/m per loaded ball, assumed (light)

support:                      # Sawalhi & Randall (2008) support chain, physics.md s.5
  inner_race_mass: 3.26
  housing_mass: 6.64
  housing_stiffness: 1.51e+7
  housing_damping: 2211.0
  resonator_mass: 1.0
  resonator_stiffness: 8.88e+9   # ~15 kHz sensor resonance
  resonator_damping: 9425.0     # zeta = 0.05

operating:
  speed_rpm: 1500.0           # paper section III.B
  load_torque: 20.0           # N m on the pinion, paper section III.B

fault:                        # healthy by default; the paper's spall is 2 x 20 x 1 mm at L = 1.8 mm
  spall:
    length: 0.0               # along the involute profile (arc length)
    width: 0.0                # across the face
    depth: 0.0
    position: 0.0018          # the paper's L, read as position_reference says
    tooth: 0                  # the tooth entering contact at pinion angle 0
    position_reference: root  # L along the profile from the root circle (issue 10; or active_start, pitch)
    model: slice              # every compliance term over the loaded width (or section: eqs 30-32)
  crack:
    angle_deg: 0.0            # central angle of the crack front; depth a = R (1 - cos(angle/2))
    initial_angle_deg: 0.0    # theta in f = [1 - cos(phi + theta + pi)]/2 (paper eq 38)
    whirl_model: paper        # paper: breathing + whirl e_w = R_w cos(phi + theta) in the TE
                              # (eqs 43-46; counts the cracked shaft's extra deflection twice);
                              # breathing_only: the breathing stiffness alone (see config.py CrackFault)
  tooth_crack:                # root crack (Tian 2004; Chen & Shao 2011); depth 0 = none
    gear: pinion
    tooth: 0
    depth: 0.0
    angle_deg: 45.0           # to the tooth centre line
  tooth_chip:                 # profile above r_a - chip gone; 0 = none
    gear: pinion
    tooth: 0
    chip: 0.0
  missing_tooth:               # -1 = none
    gear: pinion
    tooth: -1
  bearing:                    # local bearing defect (Sawalhi & Randall 2008, MSSP 22)
    kind: none                # none, outer (race), inner (race) or ball
    bearing: 1                # shaft number: 1 the pinion's, 2 the gear's
    width: 0.0                # m along the rolling direction; a ball drops into it by at most
    depth: 0.0                # min(depth, r_b - sqrt(r_b^2 - (width/2)^2))
    angle_deg: 0.0            # from the centre of the bearing's load zone
    slip: 0.01                # cage speed's random deviation, std (Randall & Antoni 2011: 1-2 %)

manufacturing:                # the realistic healthy gearbox (physics.md section 9)
  ideal: false                # true = the paper's perfect teeth (no pitch errors, no runout)
  accuracy_grade: 6           # ISO 1328 grade 1..11: f_pT, F_pT from ISO 1328-1:2013 (5), (6),
                              # runout F_rT = 0.8 F_p from ISO 1328-2:1997 annex B
  seed: 0                     # seed of the drawn pitch errors and eccentricities

signal:
  sample_rate: 51200.0        # Hz; the 15 kHz sensor resonance stays below 0.4 fs
  noise_std: 0.0015           # m/s^2 RMS: broadband resolution of a PCB 352C33 accelerometer,
                              # 0.00015 g over 1 Hz-10 kHz (data sheet)
  seed: 0

numerics:
  radians_per_step: 1.0       # |lambda| dt of the stiffest mode (16.1 kHz sensor resonators): the
                              # RK4 step follows from the model, 9.77 us (2 per sample) at 51.2 kHz
  event_substeps: 3           # a step in which a contact opens or closes (a tooth pair enters,
                              # leaves, parts or meets again) is taken again as this many
                              # sub-steps; 1: none (README, "Contact events")
  scheme: rk4                 # rk4 | lawson: the resonators' mounts solved exactly, the step set by
                              # the 6.2 kHz mesh mode (numerics.py; README, "Integration schemes")
