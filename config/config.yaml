# The study pipeline's configuration (checked against workflow/schemas/config.schema.yaml at start-up).
# The default reproduces the paper's cart-pole study on 24 simulated participants:
#   snakemake --cores all
# Analyse another study folder in the raw format (data/raw/README.md) instead:
#   snakemake --cores all --config raw_dir=PATH [results_dir=OUT]

# The study to analyse; null: simulate one (simulation:) into <results_dir>/raw/simulated.
raw_dir: null
# The expert demonstrations (a study folder with one subject `expert`); null: simulate them (expert:).
expert_dir: null
results_dir: results

simulation:            # the embedded simulated participants (python -m ergimit simulate-study)
  seed: 2021
  subjects: 24
  sets: 3
  attempts: 30         # per set
  duration: 30.0       # s per attempt

expert:                # the simulated expert study (3 optimal-controller positives, 3 deliberate failures)
  seed: 2021

# The rule that picks each subject's demonstrations; null: the study's own (selection: in its study.yaml),
# else the paper's: best 3 of set 3 as positives, 3 unsuccessful of set 1 as negatives. E.g.
#   --config 'selection={rule: extremes, positives: {set: 1, count: 3}, negatives: {set: 1, count: 3}}'
selection: null

features:              # the task space (theta, theta_dot): basis order and the theta_dot box
  K: 10
  theta_dot_max: 15.0  # wide enough for spinning attempts (a narrower box piles them onto its edge)

learning:
  negative_weight: 0.5   # gamma in phi = (P - gamma N) / (1 - gamma)
  representation: spectral   # or kernel: random Fourier features (frequencies, frequency_seed, bandwidth: null = Scott's rule)

reconstruction:        # ergodic SAC from the hanging start
  duration: 30.0       # s
  seeds: [0, 1, 2]
  replicate_seeds: [3, 4, 5]   # the replicate: other perturbed starts, every verdict again (null: none)
  sac: {}              # overrides of ergimit.control.sac.SACConfig, e.g. {q: 1.0e5, horizon: 2.0}

stats:                 # the statistics beside the paper's paired tests (docs/method.md §6)
  alpha: 0.05          # level of every test (the Holm family, non-inferiority, power and sensitivity)
  noninferiority_margin: 0.2   # "at least as good"/"comparable": this share of what the reference achieves
                               # over the failed attempts (docs/method.md 6.3)
  bootstrap: {resamples: 9999, confidence: 0.95, seed: 2021}   # BCa CIs of the paired mean differences
  power: 0.8           # target power of the sensitivity table

sweep:                 # a parameter sweep (rule `sweep`, see config/sweep.yaml); table null runs none
  table: null          # TSV of settings, columns among K, horizon, q, negative_weight; first row = baseline
  subjects: 24         # the first N subjects of the study
  seeds: [0]

figures:
  example_subject_rule: nearest_demo_success   # Fig. 3's subject: whose demos' mean success time is nearest
  example_demo_success_s: 5.6                   #   this (s; the paper's Subject 6), or "configured":
  example_subject: S06                          #   this subject (if it has all three definitions)

report:
  gap_tolerance_s: 0.2   # stays in the success set separated by less than this (s) count as one stay

arm:                   # the robot-arm tasks (paper §IV): scripted demos, definitions over (x, y), runs on the arm
  demo_seed: 0         # the scripted keyboard operator of the demonstrations (python -m ergimit arm-demos)
  seed: 0              # random starts and planner seeds of the runs (run r starts alike for every definition)
  runs: 10             # per definition and task
  duration: {reaching: 25.0, cleaning: 60.0}   # s per run
  K: 8                 # basis order per dimension over (x, y)
  negative_weight: 0.5 # gamma in phi = (P - gamma N) / (1 - gamma)
  speed_limit: 0.1     # m/s per axis, the planner's double integrator
  accel_limit: 0.5     # m/s^2 per axis
  sac: {}              # overrides of the arm's SAC settings (ergimit/arm/plan.py ARM_SAC), e.g. {horizon: 1.5}
  figure_run: 1        # the run drawn in Figs. 5 and 6
  safety: learned      # none | learned: an extra column posneg+safe (posneg behind its learned avoid set's barrier)
  safety_threshold: 1.0  # the learned avoid set: negatives' density above this x uniform where posneg < 0
