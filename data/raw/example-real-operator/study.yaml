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
design:
  sets:
    1: "one session: the operator's attempts at the swing-up, as recorded"
  participants: one experienced operator of the lab's rig (a person, recorded)
selection:
  rule: extremes
  positives:
    set: 1
    count: 3
    require_success: true
  negatives:
    set: 1
    count: 3
