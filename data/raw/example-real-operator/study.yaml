name: example-real-operator
plant:
  mass: 0.1
  length: 2.0
  damping: 0.1
  gravity: 9.81
  accel_limit: 20.0
  speed_limit: 64.0
  track_half_length: 5.0
  sample_rate: 60.0
protocol:
  sets: 1
  attempts_per_set: 30
  attempt_length: 10.0
  success:
    theta: 0.4
    theta_dot: 0.75
  length_tolerance: 0.033333
  stop_at_success: true
