# The condition-monitoring benchmark: every fault type at three severities, and
# healthy-only runs for the false-alarm rate, three seeds each; 360 s of signal.
name: cm-benchmark
detection_window_s: 3.0
node:
  noise_std: 0.02           # m/s^2 of sensor noise, so that seeds differ
seeds: [1, 2, 3]
scenarios:
  - name: healthy
    duration_s: 30.0
  - name: spall
    fault: spall            # severities: spall_width_mm 5 / 10 / 40 (2 mm long, 1 mm deep)
    severities: [mild, moderate, severe]
    run_in_s: 10.0
    after_s: 5.0
  - name: crack
    fault: crack            # severities: crack_angle_deg 20 / 45 / 60
    severities: [mild, moderate, severe]
    run_in_s: 10.0
    after_s: 5.0
