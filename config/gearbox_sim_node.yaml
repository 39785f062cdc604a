# Parameters of the gearbox_sim node (gearbox_sim_ros), the paper's gearbox at
# its default operating point, healthy. Start it with
#   gearbox_sim_node --ros-args --params-file config/gearbox_sim_node.yaml
# Names carry their unit where it is not SI. Doubles must be written with a
# decimal point (20.0, not 20): ROS rejects an integer for a double parameter.
#
# read-only = fixed while running (give it here or with -p name:=value at start);
# live      = `ros2 param set /gearbox_sim NAME VALUE` (or `gearbox-ros set NAME=VALUE`)
#             while running; applies at the next chunk boundary, a set of several
#             values (set_parameters_atomically) applies together.
gearbox_sim:
  ros__parameters:
    # ---- model configuration (read-only) ---------------------------------
    config_file: ""            # model YAML (gears, material, bearings, ...); "" = built-in paper gearbox
    # The values below override config_file (their defaults come from it).
    sample_rate: 51200.0       # Hz, output sample rate of every signal
    radians_per_step: 1.0      # rad, integrator accuracy: |lambda| dt of the model's stiffest mode (the step follows; 9.77 us here)
    seed: 0                    # seed of the measurement noise
    pinion_teeth: 25
    gear_teeth: 53
    module_mm: 3.0             # mm
    pressure_angle_deg: 20.0   # deg
    pinion_face_width_mm: 60.0 # mm
    gear_face_width_mm: 50.0   # mm (the narrower face is the contact width)

    # ---- operating point (live) ------------------------------------------
    speed_rpm: 1500.0          # rpm, pinion speed (f_r1 = 25 Hz)
    load_torque_nm: 20.0       # N m, load torque on the pinion

    # ---- faults (live) ---------------------------------------------------
    # Spall on the driving flank of one pinion tooth; any of length, width or
    # depth at 0 = no spall. The paper's spall: 2.0 x 20.0 x 1.0 mm.
    spall_length_mm: 0.0       # mm along the involute profile, 0..20
    spall_width_mm: 0.0        # mm across the face, 0..contact width (50)
    spall_depth_mm: 0.0        # mm, 0..10
    spall_position_mm: 1.8     # mm from the pitch circle to the spall's rootward edge (+ = to the tip)
    spall_tooth: 0             # 0..pinion_teeth-1, 0 = the tooth in contact at pinion angle 0
    # Breathing transverse crack on shaft 1; 0 = no crack.
    crack_angle_deg: 0.0       # deg, 0..180, central angle of the crack front
    crack_initial_angle_deg: 0.0  # deg, -360..360, phase of the breathing function

    # ---- signal ----------------------------------------------------------
    noise_std: 0.0             # m/s^2, accelerometer noise (live)
    chunk_duration: 0.1        # s per published chunk (read-only): 5120 samples at 51.2 kHz
    warmup: 0.1                # s simulated and discarded before sample 0 (read-only)
    frame_prefix: "gearbox"    # frames gearbox/sensor1, gearbox/sensor2, gearbox/pinion (read-only)

    # ---- pacing and topics (read-only) -----------------------------------
    rate_factor: 1.0           # simulated s per wall-clock s; 1 = real time, 0 = as fast as
                               # possible; anything but 1 also publishes /clock
    max_lag: 1.0               # s behind schedule before giving up the lag (counted as
                               # skipped) instead of catching up
    history_duration: 5.0      # s of chunks kept for slow reliable subscribers (QoS depth)
    fault_period: 1.0          # s (simulated) between fault-state repeats (0 = only on change)
    diagnostics_period: 1.0    # s (wall clock) between /diagnostics messages

    # ---- scenario (live) -------------------------------------------------
    scenario_file: ""          # timed fault changes (YAML) started at the next chunk boundary

    # ---- recording (live) ------------------------------------------------
    record: false              # true = record every published message to a new bag
    record_directory: "."      # each recording creates gearbox_sim_<date>-<time>/ in here
    record_split_duration: 0.0 # s, start a new bag file after this long (0 = never)
    record_split_size_bytes: 0 # bytes, start a new bag file at this size (0 = never)
