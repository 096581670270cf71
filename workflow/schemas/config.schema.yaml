$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the ergimit study pipeline (config/config.yaml). Validated at start-up; defaults
  are filled in for keys left out.
type: object
additionalProperties: false
properties:
  raw_dir:
    description: study folder in the raw format to analyse; null simulates one (see simulation)
    type: [string, "null"]
    minLength: 1
    default: null
  expert_dir:
    description: expert study folder (one subject named expert); null simulates it (see expert)
    type: [string, "null"]
    minLength: 1
    default: null
  results_dir:
    description: where every output goes
    type: string
    minLength: 1
    default: results
  simulation:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed: {type: integer, minimum: 0, default: 2021}
      subjects: {type: integer, minimum: 1, maximum: 99, default: 24}
      sets: {type: integer, minimum: 1, default: 3}
      attempts: {type: integer, minimum: 1, default: 30, description: attempts per set}
      duration: {type: number, exclusiveMinimum: 0, default: 30.0, description: seconds per attempt}
  expert:
    type: object
    additionalProperties: false
    default: {}
    properties:
      seed: {type: integer, minimum: 0, default: 2021}
  selection:
    description: >
      the rule that picks each subject's demonstrations (ergimit/study/design.py); null: the study's own
      (selection: in its study.yaml), else the paper's (set-3 positives, set-1 negatives)
    type: [object, "null"]
    additionalProperties: false
    properties:
      rule: {enum: [sets, extremes, labels], default: sets,
             description: "sets: the paper's; extremes: best and worst by success time (one session); labels: labelled only"}
      positives:
        type: object
        additionalProperties: false
        default: {}
        properties:
          set: {type: integer, minimum: 1, default: 3, description: set whose best attempts are the positives}
          count: {type: integer, minimum: 1, default: 3}
          require_success: {type: boolean, default: true, description: a positive must enter the success set}
      negatives:
        type: object
        additionalProperties: false
        default: {}
        properties:
          set: {type: integer, minimum: 1, default: 1, description: set whose unsuccessful attempts are the negatives}
          count: {type: integer, minimum: 1, default: 3}
  features:
    type: object
    additionalProperties: false
    default: {}
    properties:
      K: {type: integer, minimum: 1, maximum: 30, default: 10, description: highest basis order per dimension}
      theta_dot_max: {type: number, exclusiveMinimum: 0, default: 15.0, description: rad/s half-width of the box}
  learning:
    type: object
    additionalProperties: false
    default: {}
    properties:
      negative_weight: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.5}
      representation:
        description: "spectral: the paper's cosine basis up to features.K; kernel: random Fourier features of a Gaussian kernel over the demos' signed sample measure (docs/engine.md)"
        enum: [spectral, kernel]
        default: spectral
      frequencies: {type: integer, minimum: 1, maximum: 4096, default: 64, description: "kernel: random frequencies (2 x this many coefficients)"}
      frequency_seed: {type: integer, minimum: 0, default: 0, description: "kernel: seed of the frequencies"}
      bandwidth:
        description: "kernel: Gaussian bandwidth per feature (theta in rad, theta_dot in rad/s); null: Scott's rule over all the demos' samples"
        type: [array, "null"]
        items: {type: number, exclusiveMinimum: 0}
        minItems: 1
        default: null
  reconstruction:
    type: object
    additionalProperties: false
    default: {}
    properties:
      duration: {type: number, exclusiveMinimum: 0, default: 30.0, description: seconds from the hanging start}
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0, 1, 2]
      replicate_seeds:
        description: "the replicate: the same definitions reconstructed from these other perturbed starts, every claim's verdict computed again (a changed verdict is borderline); null: no replicate"
        type: [array, "null"]
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [3, 4, 5]
      sac:
        description: overrides of ergimit.control.sac.SACConfig
        type: object
        additionalProperties: false
        default: {}
        properties:
          q: {type: number, exclusiveMinimum: 0}
          R: {type: number, exclusiveMinimum: 0}
          horizon: {type: number, exclusiveMinimum: 0}
          dt: {type: number, exclusiveMinimum: 0}
          substeps: {type: integer, minimum: 1}
          replan_every: {type: integer, minimum: 1}
          gamma: {type: number, exclusiveMaximum: 0}
          beta: {type: number, exclusiveMinimum: 0}
          duration: {type: number, exclusiveMinimum: 0}
          omega: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
          max_backtracks: {type: integer, minimum: 0}
          barrier_weight: {type: number, minimum: 0}
          memory: {type: boolean}
          q_per_horizon: {type: boolean}
          explore: {type: number, minimum: 0}
          track_soft_margin: {type: number, minimum: 0}
          controller: {type: string, enum: [sac, sac+ilqr], description: "ergodic SAC alone, or each plan refined by an ergodic iLQR step"}
          sac_every: {type: integer, minimum: 0, description: "sac+ilqr: SAC's action search every this many control steps"}
          ilqr_mu: {type: number, minimum: 0}
          start_spread: {type: number, minimum: 0, description: "rad: each seed starts at theta = pi + U(-s, s)"}
          density_weight: {type: number, minimum: 0}
          wall_alpha: {type: number, exclusiveMinimum: 0, maximum: 1}
  stats:
    description: the statistics beside the paper's paired tests (docs/method.md §6)
    type: object
    additionalProperties: false
    default: {}
    properties:
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.05,
              description: "level of every test (the Holm family, the non-inferiority tests, the power table)"}
      noninferiority_margin: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.2,
                              description: "margin of the 'at least as good' and 'comparable' claims: this share of what the reference achieves over the failed attempts (docs/method.md 6.3)"}
      bootstrap:
        type: object
        additionalProperties: false
        default: {}
        properties:
          resamples: {type: integer, minimum: 100, default: 9999}
          confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
          seed: {type: integer, minimum: 0, default: 2021}
      power: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.8,
              description: target power of the sensitivity table}
  sweep:
    description: a parameter sweep (rule sweep); table null runs none
    type: object
    additionalProperties: false
    default: {}
    properties:
      table:
        description: TSV of settings, columns among K, horizon, q, negative_weight; the first row is the baseline
        type: [string, "null"]
        minLength: 1
        default: null
      subjects: {type: integer, minimum: 1, default: 24, description: the first N subjects of the study}
      seeds:
        type: array
        items: {type: integer, minimum: 0}
        minItems: 1
        uniqueItems: true
        default: [0]
  figures:
    type: object
    additionalProperties: false
    default: {}
    properties:
      example_subject_rule:
        enum: [nearest_demo_success, configured]
        default: nearest_demo_success
        description: "Fig. 3's subject: nearest_demo_success (demos' mean success time nearest example_demo_success_s) or configured (example_subject)"
      example_demo_success_s: {type: number, minimum: 0, default: 5.6, description: "the nearest_demo_success rule's target (s)"}
      example_subject: {type: string, default: S06, description: "Fig. 3's subject under the configured rule"}
  report:
    type: object
    additionalProperties: false
    default: {}
    properties:
      gap_tolerance_s: {type: number, minimum: 0, default: 0.2, description: "stays in the success set separated by less than this (s) count as one"}
  arm:
    description: the robot-arm tasks (paper §IV, Figs. 5-6)
    type: object
    additionalProperties: false
    default: {}
    properties:
      demo_seed: {type: integer, minimum: 0, default: 0, description: seed of the scripted demonstrations}
      seed: {type: integer, minimum: 0, default: 0, description: seed of the runs' starts and planner}
      runs: {type: integer, minimum: 1, default: 10, description: runs per definition and task}
      duration:
        type: object
        additionalProperties: false
        default: {}
        properties:
          reaching: {type: number, exclusiveMinimum: 0, default: 25.0, description: seconds per reaching run}
          cleaning: {type: number, exclusiveMinimum: 0, default: 60.0, description: seconds per cleaning run}
      K: {type: integer, minimum: 1, maximum: 30, default: 8, description: basis order per dimension}
      negative_weight: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.5}
      speed_limit: {type: number, exclusiveMinimum: 0, default: 0.1, description: m/s per axis}
      accel_limit: {type: number, exclusiveMinimum: 0, default: 0.5, description: m/s^2 per axis}
      sac:
        description: overrides of the arm's SAC settings (ergimit/arm/plan.py ARM_SAC)
        $ref: "#/properties/reconstruction/properties/sac"
        default: {}
      figure_run: {type: integer, minimum: 1, default: 1, description: the run drawn in Figs. 5 and 6}
      safety:
        description: "learned: also run posneg behind the barrier of its learned avoid set (column posneg+safe)"
        enum: [none, learned]
        default: learned
      safety_threshold: {type: number, exclusiveMinimum: 0, default: 1.0, description: "avoid set: negatives' density above this x uniform where posneg < 0"}
