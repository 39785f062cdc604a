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
# The key /** matches the node under any name and namespace (ros2 launch ...
# namespace:=line1 runs /line1/gearbox_sim): a key "gearbox_sim" would match only
# /gearbox_sim and be ignored silently elsewhere. Give each node its own file.
/**:
  ros__parameters:
    # ---- model configuration (read-only) ---------------------------------
    config_file: ""            # model YAML (gears, material, bearings, ...); "" = built-in paper gearbox
    # The values below override config_file (their defaults come from it).
    sample_rate: 51200.0       # Hz, output sample rate of every signal
    radians_per_step: 1.0      # rad, integrator accuracy: |lambda| dt of the model's stiffest mode (the step follows; 9.77 us here)
    seed: 0                    # seed of the measurement noise
    ideal: false               # true = the paper's perfect teeth (no pitch errors or runout)
    accuracy_grade: 6          # ISO 1328 accuracy grade (1..11) of the drawn pitch errors and runout
    manufacturing_seed: 0      # seed of the drawn pitch errors and runout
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
    # Spall on the loaded flank of one tooth of the pinion (the paper's) or of
    # the gear (spall_gear); any of length, width or depth at 0 = no spall.
    # The paper's spall: 2.0 x 20.0 x 1.0 mm.
    spall_length_mm: 0.0       # mm along the involute profile, 0..20
    spall_width_mm: 0.0        # mm across the face, 0..contact width (50)
    spall_depth_mm: 0.0        # mm, 0..10
    spall_position_mm: 1.8     # the paper's L: along the profile from the root circle
    spall_tooth: 0             # 0..teeth-1 of its member, 0 = the tooth in contact at angle 0
    spall_position_reference: root  # what L is measured from: root, active_start or pitch
    spall_model: slice         # slice (every compliance term over the loaded width) or section
    spall_gear: pinion         # the spalled member: pinion or gear (the 53-tooth wheel)
    # Breathing transverse crack on shaft 1; 0 = no crack.
    crack_angle_deg: 0.0       # deg, 0..180, central angle of the crack front
    crack_initial_angle_deg: 0.0  # deg, -360..360, phase of the breathing function
    crack_whirl_model: paper   # paper (breathing + whirl) or breathing_only
    tooth_crack_gear: pinion   # tooth root crack (Tian 2004): pinion or gear
    tooth_crack_tooth: 0       # its tooth, 0 = the tooth in contact at angle 0
    tooth_crack_depth_mm: 0.0  # mm, 0 = none
    tooth_crack_angle_deg: 45.0  # deg to the tooth centre line, 1..89
    tooth_chip_gear: pinion    # chipped tooth: pinion or gear
    tooth_chip_tooth: 0
    tooth_chip_mm: 0.0         # mm of profile gone, measured down from the tip; 0 = none
    missing_tooth_gear: pinion  # missing tooth: pinion or gear
    missing_tooth_tooth: -1    # -1 = none (a missing tooth diverges today: README)
    # Local bearing defect; none, or width or depth 0 = no defect.
    bearing_defect: none       # none, outer (race), inner (race) or ball
    bearing_defect_bearing: 1  # 1 = the pinion shaft's bearing, 2 = the gear shaft's
    bearing_defect_width_mm: 0.0  # mm along the rolling direction, 0..10
    bearing_defect_depth_mm: 0.0  # mm, 0..2 (a ball drops at most r_b - sqrt(r_b^2 - (w/2)^2))
    bearing_defect_angle_deg: 0.0  # deg from the centre of the load zone, -360..360
    bearing_defect_slip: 0.01  # cage slip, std of its speed deviation (fraction, 0..0.05)

    # ---- signal ----------------------------------------------------------
    noise_std: 0.0015          # m/s^2, accelerometer noise (live); 0.0015 = a PCB 352C33's
                               # broadband resolution (0.00015 g RMS, data sheet)
    chunk_duration: 0.1        # s per published chunk (read-only): 5120 samples at 51.2 kHz
    warmup: 0.1                # s simulated and discarded before sample 0 (read-only)
    wait_for_subscribers: 0    # before sample 0, wait (<= 30 s) until the gearbox/* topics have
                               # this many subscriptions in all, so they get the first chunk (read-only)
    frame_prefix: ""           # root frame (read-only); "" = from the namespace: gearbox in /,
                               # line1/gearbox in /line1 (frames <prefix>/sensor1, .../pinion;
                               # their static transforms on /tf_static)

    # ---- pacing and topics (read-only) -----------------------------------
    rate_factor: 1.0           # simulated s per wall-clock s; 1 = real time, 0 = as fast as
                               # possible; anything but 1 also publishes /clock.
                               # use_sim_time:=true (ROS's own parameter) makes the node
                               # follow an external /clock instead; it needs rate_factor 1
    max_lag: 1.0               # s behind schedule before giving up the lag (counted as
                               # skipped) instead of catching up
    history_duration: 5.0      # s of chunks kept for slow reliable subscribers (QoS depth)
    fault_period: 1.0          # s (simulated) between fault-state repeats (0 = only on change)
    diagnostics_period: 1.0    # s (wall clock) between /diagnostics messages
    channel_stats: true        # gearbox/stats: RMS, peak, kurtosis, crest per channel, per chunk
    preview_rate: 200.0        # points/s of gearbox/preview (min/max/mean/RMS per 256-sample bin; 0 = off)
    accel_sample_format: "float32"  # gearbox/accel precision: float32 (data) or float64 (data64, 2x bytes)
    foxglove_port: -1          # Foxglove WebSocket server for stats, preview, fault state (-1 = off, 0 = any port)
    foxglove_host: "127.0.0.1" # its bind address

    # ---- scenario (live) -------------------------------------------------
    scenario_file: ""          # timed fault changes (YAML) started at the next chunk boundary
    profile: ""                # speed/load profile inside the kernel from the next chunk boundary,
                               # e.g. "run-up:from_rpm=300,to_rpm=3000,duration=2" (model/profiles.py)
    speed_ramp_rate_rpm_s: 1000.0  # rpm/s a set of speed_rpm ramps at (0 = at once; read-only)

    # ---- recording (live) ------------------------------------------------
    record: false              # true = record every published message to a new bag
    record_directory: "."      # each recording creates gearbox_sim_<date>-<time>/ in here
    record_split_duration: 300.0         # s, start a new bag file after this long (0 = never)
    record_split_size_bytes: 1000000000  # bytes, or at this size (0 = never); 5 min is ~560 MB
    # (read-only) the only directories where record_directory, scenario_file and the
    # load_scenario / start_recording services may read or write (and below them;
    # relative to the working directory at start; symlinks and .. are resolved)
    allowed_directories: [".", "~/.ros/gearbox_sim"]
