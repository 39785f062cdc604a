# A quick check of a detector: one healthy run and the strongest spall and crack,
# one seed; about 36 s of signal (under 2 minutes of wall time, see the README).
name: smoke
detection_window_s: 3.0     # a detection counts if it comes within 3 s of the onset
node:
  noise_std: 0.02           # m/s^2 of sensor noise, so that seeds differ
seeds: [1]
scenarios:
  - name: healthy
    duration_s: 12.0
  - name: spall
    fault: spall
    severities: [severe]
    run_in_s: 8.0
    after_s: 4.0
  - name: crack
    fault: crack
    severities: [severe]
    run_in_s: 8.0
    after_s: 4.0
