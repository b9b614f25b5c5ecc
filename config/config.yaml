# humanjoint configuration. Every key is explained in config/README.md and
# checked against workflow/schemas/config.schema.yaml when the workflow loads.
#
# The default cohort below is SYNTHETIC: each subject's `synthetic:` block is
# the written ground truth (true NMM constants, hidden stiffness law) from
# which the workflow generates raw 1 kHz trials. No fitting stage reads it.
# A real subject has `raw_dir:` instead (docs/data-formats.md, "Adding a subject").

analysis:
  dt: 0.02                # analysis step [s] (thesis Section 4.2)
  h: 0.001                # simulation step [s] (docs/model.md)
  law_clock: substep      # a law updated every simulation step; hold = once per 20 ms step, the thesis's (docs/model.md)
  filter:                 # anti-aliasing + derivative filter (humanjoint/signals.py)
    cutoff_hz: 10.0
    order: 4
  limits:                 # raw-data validation (docs/data-formats.md)
    min_rate_hz: 50.0
    uniform_tolerance: 0.01
    max_abs_theta_rad: 1.75
    max_abs_torque_nm: 50.0
    min_duration_s: {disturbance: 20.0, step: 1.0}

constant:                 # constant-parameter fits (thesis Sections 2.6.1, 3.2, 5.4)
  subject_free: auto          # those of K0 B0 G Ki tau_v w_p Kp Kd the step trials identify (the identifiability check) -> {subject}_nmm.json
  trial_free: [K0]            # fitted per trial, the rest at the subject's constants (thesis: K only)
  bounds:                     # search ranges [lower, upper], SI units (NMM constant names)
    K0: [-50.0, 100.0]        # N m/rad, the stiffness bounds of Eq. 4.3
    B0: [0.0, 10.0]           # N m s/rad
    G: [0.25, 40.0]           # -, the range Section 3.2.1 found stable

sensitivity:              # one-factor-at-a-time sweeps of the SSE (thesis Section 3.2)
  trials:                 # disturbance trials to sweep: the thesis used subject 2, trial 2
    - {subject: S2, trial: 2}
  gain: {min: 0.25, max: 40.0, n: 100, spacing: log}       # G [-] (Section 3.2.1)
  damping: {min: 0.05, max: 2.0, n: 100, spacing: log}     # B [N m s/rad] (Section 3.2.2)
  stiffness: {min: -1.0, max: 20.0, n: 106, spacing: linear}  # K [N m/rad] (Section 3.2.3)

figures:                  # which data the thesis figures show
  step_subject: S2        # Fig. 2.5: the representative subject's step trials
  disturbance_trial: {subject: S2, trial: 1}   # Figs 2.6, 2.7: subject 2, trial 1
  profile_trial: {subject: S2, trial: 2}       # Figs 4.1, 4.2: subject 2, trial 2

profiles:                 # optimized k(t) and B per disturbance trial (thesis Chapter 4)
  methods: [interval, full]   # interval: 1 s intervals in sequence (the thesis); full: the whole trial at once
  analysis_s: 20.0        # seconds of each trial fitted (1000 steps at 50 Hz)
  k_bounds: [-50.0, 100.0]  # N m/rad (Eq. 4.3)
  dk_max: 200.0           # k' [N m/rad] (Eq. 4.4)
  ddk_max: 2.0            # k'' [N m/rad] (Eq. 4.9)
  interval_s: 1.0         # interval length [s] (Section 4.2.1), also B's (Eq. 4.15)
  optimize_damping: true  # B per interval optimized with k (Section 4.5)
  B_bounds: [0.02, 2.0]   # N m s/rad
  solver:                 # Gauss-Newton with exact Jacobians (humanjoint/profiles/base.py)
    max_iter: 40
    rtol: 1.0e-4          # stop when an iteration lowers the SSE by less than this fraction of itself
    atol: 3.0e-7          # ... or by less than this fraction of the constant-stiffness SSE
    min_damping: 1.0e-6
    damping_floor: 1.0e-3
    reuse_tol: 0.05       # keep the Jacobian for the next step while the model predicted the last within 5 %
    max_reuse: 8          # ... for at most this many steps in a row (0: a fresh Jacobian every step)
    interval: {max_iter: 100}
    full: {atol: 3.0e-8, damping_floor: 0.03, max_iter: 60}  # one exact QP per step (exact_qp: true)
  regularization:         # how closely each profile fits its trial (docs/methods/chapter4.md)
    method: reml          # reml: noise model and smoothness from the trial itself; fixed: the solver's stopping rule
    reml: {knot_steps: 3, torque_knot_steps: 4, level: 0.95, torque: trial}   # spline knots of k and of the unknown torque [steps]; band level; torque noise: each trial's own, or the subject's (median of its trials', docs/methods/chapter4.md)
  recovery_min_abs_theta_rad: 0.05  # k(t) is compared with the truth only where |theta| >= this
  recovery_skip_s: 1.0    # ... and after the first second
  controller: step        # step: the step-fitted constants; joint: refitted with the profiles (docs/methods/controller.md: why step stays the default)
  controller_joint:       # profiles and controller in turn, on every other disturbance trial; the rest held out
    method: interval      # the profile method of the rounds
    max_iter: 3           # rounds at most
    min_gain: 0.01        # a round is kept when it lowers the held-out SSE by more than this fraction
    use_steps: true       # the step trials are refitted too (K0 held)
    delay_rounds: 20      # delay search / gradient fit alternations per refit at most
    failed_profile: retry # a training trial whose profile fails: retried with the other method, else left out
    step_guard: true      # a round may not fit the step trials worse than the step constants ...
    step_split: false     # every step trial refitted and judged (true: every other one held out of the refit)
    step_tolerance: 0.0   # ... by more than this fraction of round 0's (any in [0, 0.042) decides alike: docs/methods/controller.md)
  # the targets every synthetic trial of both paradigms is judged by, on every sample after the first
  # second (results/tables/recovery_targets.csv; docs/methods/recovery.md)
  recovery_targets: {method: full, corr_min: 0.95, rms_over_sd_max: 0.25, coverage: [0.90, 0.98]}

validation:               # laws on trials and subjects they were not fitted on (thesis Sections 5.4, 7.1)
  strategies: [as_is, refit_constants, refit_law, refit_subject, constants_only, leave_one_out, halves, halves_quadratic]   # docs/methods/validation.md explains each (rescreen: opt-in); each paradigm runs those it has
  max_train: 3            # each refit uses the subject's 3 nearest other trials (never the scored one)
  refit_constants_free: [G, B0]   # NMM constants re-fitted with the law kept (the thesis's hypothesis)
  mixed_model: combined   # whose kept terms the mixed model of Section 7.1 tests
  mixed_stride: 5         # one sample in 5 (autocorrelation)
  mixed_samples: abs_theta     # samples where |theta| >= mixed_min_abs_theta_rad (identifiable: the profile's band)
  mixed_min_abs_theta_rad: 0.05
  mixed_skip_s: 3.0       # after the early stiffness swing
  mixed_alpha: 0.01       # a term is subject-specific when its between-subject shift is significant at this level
  mixed_relevance: 0.25   # ... and the subjects' coefficients differ by more than this fraction of the larger (the truth's margin too)
  mixed_relevance_sensitivity: [0.0, 0.1, 0.25, 0.5]   # the verdicts at these margins as well (results/validation/mixed_relevance.csv)

bench:                    # the motor bench of Chapter 6, simulated (replaces the dSPACE rig)
  law_model: combined     # whose law.json the bench runs (a key of `models:`)
  constant_k: 1.2         # N m/rad, the constant stiffness compared (Section 6.2.1)
  step_deg: 20.0          # step size [deg] (Section 6.2.1)
  step_t_end: 5.0         # s
  speed: 0.2              # set-point rotation [rad/s] (Section 6.2.2)
  amplitude: 0.4          # rubber-band torque amplitude [N m] (Eq. 6.2)
  rotation_t_end: 30.0    # s
  motor:                  # humanjoint/bench/motor.py explains each constant
    J: 2.0e-3             # kg m^2, rotor + printed arm
    B: 1.0e-3             # N m s/rad
    P: 0.8                # PD gains (Section 6.1.2)
    D: 0.6
    control_gain: 7.5     # gain block: P * 7.5 = the NMM's Kp (Section 6.2)
    law_gain: 1.0
    h: 1.0e-4             # controller step [s] (Section 6.1.2)
  replay: true            # a third test: the model's first training trial's torque replayed on the arm
  actuator:               # a variable-stiffness actuator in place of the software spring (docs/robot.md)
    k_min: 1.1111111111   # N m/rad: k_max / 90, the 30-2700 span of demonstrated VSA joints (thesis 1.2)
    k_max: 100.0          # N m/rad: the upper stiffness bound (thesis 4.2.2, Eq. 4.3)
    rate: 200.0           # N m/rad/s: the full range in ~0.5 s (a documented choice, docs/robot.md)
    thesis_law: true      # also run the thesis's Table 5.4 law, which asks for negative stiffness
    refit_max_iter: 200   # SLSQP iterations of the refit with k >= k_min
  blend:                  # k = c_0 + g sum_{j>=1} c_j phi_j (thesis 7.2.3)
    gains: [0.0, 0.25, 0.5, 0.75, 1.0]
    light_curtain_on_s: 5.0   # a person breaks the light curtain: g 0 -> 1 (Fig. 7.1)
    light_curtain_off_s: 15.0 # the person leaves: g 1 -> 0
    ramp_s: 0.0           # each switch of g as a ramp of this length [s] (0: a step; the rate limit still holds)
  terms:
    scales: [0.0, 0.5, 1.5]   # each coefficient multiplied by these, the others as fitted (7.2.4, 7.3)
  rate:
    periods_s: [0.001, 0.02]  # the law updated at 1 kHz and at the NMM's 50 Hz, beside every bench step

position:                 # imposed-position trials, task position (docs/model.md, "Imposed-position trials")
  analysis:
    rate_hz: 200.0        # analysis rate [Hz]: resolves perturbations up to 20 Hz
    cutoff_ratio: 0.2     # low-pass cut-off / rate (40 Hz at 200 Hz; the thesis grid's 10 Hz at 50 Hz)
    order: 4
    theta_op_cutoff_hz: 0.5    # theta_op = theta low-passed here when a trial has no target column
    min_perturbation_snr: 10.0 # "no perturbation": band power below 10 x the angle's noise floor
    max_target_share: 0.5      # a target that follows half of the angle's fast part carries the perturbation
  limits: {min_rate_hz: 200.0, max_abs_torque_nm: 300.0, min_duration_s: 5.0}
  constant:
    inertia: subject      # one I per subject, fitted on all its position trials (or: trial)
    reflex: auto          # the reflex pathway (delay, natural frequency, damping, gains) per trial where held-out torque says so; true, false: stated (docs/methods/position.md)
  profiles:
    methods: [interval, full]
    k_bounds: [0.0, 1000.0]   # N m/rad: the task's own (a contracting ankle reaches 150-200)
    B_bounds: [0.0, 20.0]     # N m s/rad
    optimize_damping: true    # B per interval (profiles.interval_s); k' and k'' are profiles.dk_max, ddk_max converted
    regularization: {method: discrepancy}   # noise: measured (default; local fits, k any smooth k(t)), measured_degree (their degree by held-out blocks) or operating_point; band: long_run (default: σ² x the residual score's long-run variance) or white
  laws:
    {max_factors: 4, max_power: 3, max_degree: 4, profile_method: full, samples: all, skip_s: 1.0, stride_s: 0.02,
     decide: {signals: [[theta_op], [theta_op, T0]]}}   # libraries weighed against all five signals (decisions.csv)

models:                   # predictive stiffness models (thesis Table 5.1; docs/data-formats.md, "Adding a subject"), each with its training trials
  model1: {train: [{subject: S2, trial: 1}]}
  model2: {train: [{subject: S2, trial: 2}]}
  combined: {train: [{subject: S2, trial: 1}, {subject: S2, trial: 2}]}
  # imposed-position trials of the synthetic ankle A1 (its stiffness a hidden function of the angle)
  ankle_synthetic: {task: position, train: [{subject: A1, trial: 1}, {subject: A1, trial: 2}, {subject: A1, trial: 3}]}
  # one ramp-and-hold trial of A6 (a sweep up and down, its stiffness a cubic of the angle): a law from one trial
  ankle_sweep: {task: position, train: [{subject: A6, trial: 1}]}

laws:                     # how a model's law is found (thesis Chapter 5)
  library: {max_factors: 4, max_power: 3, max_degree: 4}   # candidate monomials (docs/model.md defaults)
  screen:                 # Eq. 5.1: the optimized k(t) on the library
    method: forward       # forward stepwise along the whole path; others: stepwise, lasso, lasso_path, stlsq, sr3, ssr, frols
    rule: cv              # the path's size by blocked cross-validation (one-SE rule); or bic_ess, bic, aic
    max_terms: null       # no cap: the size rule decides (results/laws/robustness.csv shows caps do not matter)
    profile_method: full  # which Chapter 4 profile is the k_optimized of Eq. 5.1
    samples: identifiable     # screen only samples where k is identifiable: where the profile's band says so ...
    min_abs_theta_rad: 0.05   # ... (samples: abs_theta: where |theta| >= this) ...
    skip_s: 3.0               # ... after the early stiffness swing of thesis Fig. 4.1
    decide: {skip_s: [1.0, 5.0], samples: [all]}   # weighed against the stated ones by held-out prediction (decisions.csv)
  prune: {threshold: 0.03, keep_constant: true}   # Eq. 5.2: the 3 % rule
  refit: {nfev_per_term: 40}
  se: {method: hac}         # standard errors: Newey-West within each run (covers on held-out synthetic subjects); or iid, block_bootstrap
  controller: {free: auto}   # none or the constants the data identify (of B0, G, w_p, tau_p, tau_v, Ki, Kp), decided by held-out prediction (decisions.csv)
  thesis_models: {model1: model1, model2: model2, combined: combined}  # Tables/Figs 5.2, 5.3, 5.4 (5.5, 5.6: combined)
  other_subject_trial: {subject: S1, trial: 1}   # Fig. 5.6: the other subject under the combined law

synthetic:                # the virtual rig shared by all synthetic subjects
  seed: 20140501
  rate_hz: 1000.0
  disturbance_duration_s: 20.0
  disturbance_band_hz: [0.1, 2.0]
  disturbance_components: 20
  disturbance_peak_nm: 1.2
  step_duration_s: 4.0
  step_onset_s: [0.8, 1.5]
  step_amplitude_deg: [10.0, 30.0]
  transient_amplitude: 6.0       # early stiffness swing [N m/rad] (thesis Fig. 4.1)
  transient_decay_s: 1.0
  transient_frequency_hz: 1.1
  law_delay_s: 0.02
  noise:
    encoder_counts_per_rev: 4096
    theta_sd_rad: 0.0003
    torque_sd_nm: 0.003
    motor_noise_sd_nm: 0.01
    motor_noise_band_hz: [0.3, 5.0]

subjects:
  # --- the two disturbance-rejection subjects (thesis Section 2.2.2) ---------
  S1:
    height_m: 1.83
    mass_kg: 79
    age: 23
    synthetic:
      trials: {step: 6, disturbance: 10}
      nmm: {K0: 0.9, B0: 0.32, G: 1.25}
      # differs from S2's in three terms and shares two (the constant and
      # D*dD*omega, same coefficients): the mixed model of Section 7.1 has a
      # general and a subject-specific part to tell apart (thesis Section 5.4)
      law: {"1": 1.8, "theta^2": 6.0, "D^2": 1.2, "dD*omega": -0.1, "D*dD*omega": 0.15}
  S2:
    height_m: 1.76
    mass_kg: 72
    age: 27
    synthetic:
      trials: {step: 6, disturbance: 10}
      nmm: {K0: 1.5, B0: 0.25, G: 1.0}
      # the term structure of thesis Table 5.4, with coefficients that keep the
      # loop stable (docs/model.md: the published ones diverge in this model); over
      # 80 random multisines max |theta| stays below 1.2 rad
      law: {"1": 1.8, "theta": 2.0, "omega": 0.25, "D": 0.7, "D*dD*theta": 1.0, "D*dD*omega": 0.15}
  # --- step-response subjects, ages 22-75 (thesis Section 2.2.1) ------------
  S3:
    height_m: 1.62
    mass_kg: 55
    age: 22
    synthetic:
      trials: {step: 6}
      nmm: {K0: 1.0, B0: 0.20, G: 1.10, tau_p: 0.14, tau_v: 0.33}
  S4:
    height_m: 1.91
    mass_kg: 95
    age: 31
    synthetic:
      trials: {step: 6}
      nmm: {K0: 1.6, B0: 0.28, G: 0.95, tau_p: 0.15, tau_v: 0.34}
  S5:
    height_m: 1.70
    mass_kg: 68
    age: 38
    synthetic:
      trials: {step: 6}
      nmm: {K0: 1.2, B0: 0.24, G: 1.05, tau_p: 0.15, tau_v: 0.35}
  S6:
    height_m: 1.58
    mass_kg: 51
    age: 45
    synthetic:
      trials: {step: 6}
      nmm: {K0: 0.8, B0: 0.22, G: 0.90, tau_p: 0.16, tau_v: 0.36}
  S7:
    height_m: 1.80
    mass_kg: 102
    age: 52
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 1.8, B0: 0.30, G: 1.00, tau_p: 0.16, tau_v: 0.37}
  S8:
    height_m: 1.66
    mass_kg: 74
    age: 58
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 1.4, B0: 0.31, G: 0.85, tau_p: 0.17, tau_v: 0.38}
  S9:
    height_m: 1.74
    mass_kg: 83
    age: 63
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 1.3, B0: 0.33, G: 0.80, tau_p: 0.17, tau_v: 0.39}
  S10:
    height_m: 1.55
    mass_kg: 60
    age: 68
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 1.1, B0: 0.35, G: 0.80, tau_p: 0.18, tau_v: 0.40}
  S11:
    height_m: 1.86
    mass_kg: 88
    age: 71
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 2.0, B0: 0.38, G: 0.75, tau_p: 0.18, tau_v: 0.41}
  S12:
    height_m: 1.69
    mass_kg: 66
    age: 75
    synthetic:
      trials: {step: 6}
      angle_unit: deg
      nmm: {K0: 1.5, B0: 0.40, G: 0.70, tau_p: 0.19, tau_v: 0.42}
  # --- imposed-position subjects: a synthetic ankle (docs/methods/position.md) ----------
  # Driven through ramp-and-hold movements over five operating angles with a small
  # pseudo-random perturbation; stiffness a hidden function of the angle (its shape differs
  # between the two), inertia and damping of the size the measured ankle trials give, and
  # a delayed velocity reflex (first-order, not the pathway's form). No height or mass: only position trials.
  A1:
    joint: ankle
    synthetic:
      trials: {position: 3}
      position:
        stiffness: {shape: exponential, k0: 90.0, rate: 4.0}   # 40 -> 200 N m/rad over -0.2..0.2 rad
        inertia: 0.016
        damping: 0.8
        reflex_gain: 6.0
  A2:
    joint: ankle
    synthetic:
      trials: {position: 2}
      position:
        stiffness: {shape: polynomial, coefficients: [60.0, -100.0, 2500.0]}   # a U: 40 -> 160 N m/rad
        inertia: 0.018
        damping: 1.1
        reflex_gain: 4.0
  # Three short subjects, each telling one story the angle law of A1, A2 does not (their truth is
  # written beside the raw files as for the others; no fitting stage reads it). A3 and A4 hold one
  # operating angle, without a reflex; A5 moves over the five angles with a strong, late reflex.
  A3:
    joint: ankle
    cycle_s: 1.5              # the movement's period: what the experimenter knows (phase model, rule position_phase)
    synthetic:
      trials: {position: 2}
      position:
        stiffness: {shape: cycle, k_low: 8.0, k_high: 96.0, cycle_s: 1.5}   # twelvefold within each 1.5 s cycle
        angles_rad: [0.05]
        length_s: 30.0        # 20 whole cycles
        inertia: 0.017
        damping: 0.7
        reflex_gain: 0.0
  A4:
    joint: ankle
    synthetic:
      trials: {position: 2}
      position:
        stiffness: {shape: ramp, k0: 25.0, gain: 7.0, T0_nm: [0.0, 12.0]}   # a contraction: k 25 -> 109 N m/rad
        angles_rad: [0.05]
        length_s: 30.0
        inertia: 0.017
        damping: 0.7
        reflex_gain: 0.0
  A5:
    joint: ankle
    synthetic:
      trials: {position: 2}
      position:
        stiffness: {shape: exponential, k0: 80.0, rate: 3.0}   # 44 -> 146 N m/rad over -0.2..0.2 rad
        inertia: 0.016
        damping: 0.8
        reflex_gain: 15.0     # 2.5 x A1's, and later
        reflex_delay_s: 0.06
  # A6 sweeps the five angles up and then down, so each half of a trial visits every angle (the halves
  # validation trains a law on the first half and scores it on the second: interpolation, not extrapolation);
  # its stiffness is a cubic of the angle, which a quadratic k(theta_op) cannot hold.
  A6:
    joint: ankle
    synthetic:
      trials: {position: 2}
      position:
        stiffness: {shape: polynomial, coefficients: [80.0, 200.0, 1500.0, 8000.0]}   # 36 -> 244 N m/rad, rising
        angles_rad: [-0.2, -0.1, 0.0, 0.1, 0.2, 0.2, 0.1, 0.0, -0.1, -0.2]
        angle_order: as_given
        hold_s: 2.0
        inertia: 0.017
        damping: 0.9
        reflex_gain: 0.0
