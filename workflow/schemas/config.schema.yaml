$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the humanjoint workflow. config/README.md explains each key
  for users; this schema is checked when the workflow loads. A node with
  `x-registry: NAME` accepts the names of that registry (humanjoint/registries.py),
  `x-registry-default: NAME` defaults to its default names, and
  `x-registry-properties` adds one property per name, and `x-registry-settings`
  adds the settings every entry's constructor takes (names, types, descriptions,
  the code's default as x-code-default; humanjoint/workflow/config/registry_schema.py):
  humanjoint.workflow.config fills these in from the registries when it loads the schema.
type: object

$defs:
  positive: {type: number, exclusiveMinimum: 0}
  band:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  nmm_constants:
    description: NMM constants (docs/model.md names and units); missing ones take docs/model.md defaults.
    type: object
    additionalProperties: false
    properties:
      K0: {type: number, description: "constant stiffness [N m/rad]"}
      B0: {type: number, description: "constant damping [N m s/rad]"}
      Kp: {type: number, description: "proportional gain [N m/rad]"}
      Ki: {type: number, description: "integral gain [N m/(rad s)]"}
      Kd: {type: number, description: "derivative gain [N m s/rad]"}
      G: {type: number, exclusiveMinimum: 0, description: "control gain [-]"}
      tau_p: {type: number, minimum: 0, description: "proprioceptive delay [s]"}
      tau_v: {type: number, minimum: 0, description: "visual delay [s]"}
      w_p: {type: number, minimum: 0, description: "proprioceptive weight [-]"}
      w_v: {type: number, minimum: 0, description: "visual weight [-]"}
      J0: {type: number, exclusiveMinimum: 0, description: "reference inertia [kg m^2]"}
  trial_ref:
    description: One trial of a subject, by number (the task is implied by the key that names it).
    type: object
    additionalProperties: false
    required: [subject, trial]
    properties:
      subject: {type: string, pattern: "^[A-Za-z0-9_-]+$"}
      trial: {type: integer, minimum: 1, maximum: 99}
  fittable:
    description: An NMM constant a fit can free (delays by a 1-D profile search; height and mass are measured).
    enum: [K0, B0, G, Kp, Ki, Kd, w_p, w_v, J0, tau_p, tau_v]
  range:
    type: array
    items: {type: number}
    minItems: 2
    maxItems: 2
  sweep:
    description: Values of one sweep, min and max included.
    type: object
    additionalProperties: false
    required: [min, max, n]
    properties:
      min: {type: number}
      max: {type: number}
      n: {type: integer, minimum: 2, maximum: 10000, description: "number of values"}
      spacing: {enum: [log, linear], default: linear, description: "log needs min > 0"}
  law:
    description: A stiffness law, term name -> coefficient in SI units (docs/model.md term names).
    type: object
    minProperties: 1
    additionalProperties: {type: number}
    propertyNames: {pattern: "^(1|[A-Za-z]+(\\^[1-9])?(\\*[A-Za-z]+(\\^[1-9])?)*)$"}

properties:
  analysis:
    description: The analysis grid and raw-data checks.
    type: object
    default: {}
    additionalProperties: false
    properties:
      dt: {$ref: "#/$defs/positive", default: 0.02, description: "analysis step [s] (thesis 4.2)"}
      h:
        type: number
        exclusiveMinimum: 0
        maximum: 0.005
        default: 0.001
        description: "simulation step [s], at most 5 ms (docs/model.md)"
      law_clock:
        enum: [substep, hold]
        default: substep
        description: "when the NMM evaluates a stiffness law: every simulation step, or once per analysis step and held (the thesis's choice; docs/model.md)"
      filter:
        description: Zero-phase Butterworth low-pass used for anti-aliasing and derivatives.
        type: object
        default: {}
        additionalProperties: false
        properties:
          cutoff_hz: {$ref: "#/$defs/positive", default: 10.0}
          order: {type: integer, minimum: 1, maximum: 8, default: 4}
      limits:
        description: Raw-data validation limits (docs/data-formats.md).
        type: object
        default: {}
        additionalProperties: false
        properties:
          min_rate_hz: {type: number, minimum: 50, default: 50.0}
          uniform_tolerance: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.01}
          max_abs_theta_rad: {$ref: "#/$defs/positive", default: 1.75}
          max_abs_torque_nm: {$ref: "#/$defs/positive", default: 50.0}
          min_duration_s:
            type: object
            default: {}
            additionalProperties: false
            properties:
              disturbance: {type: number, minimum: 0, default: 20.0}
              step: {type: number, minimum: 0, default: 1.0}

  constant:
    description: >
      Constant-parameter fits (thesis Sections 2.6.1, 3.2, 5.4): the subject's NMM
      constants on its step trials, then per trial the constants the fit frees.
    type: object
    default: {}
    additionalProperties: false
    properties:
      subject_free:
        description: >
          Constants fitted jointly on a subject's step trials (written to results/constant/{subject}_nmm.json),
          or auto: those the identifiability check admits (docs/methods/chapter2-3.md).
        oneOf:
          - {const: auto}
          - {type: array, items: {$ref: "#/$defs/fittable"}, minItems: 1, uniqueItems: true}
        default: auto
      trial_free:
        description: Constants fitted per trial (columns K, B of results/constant/{subject}.csv); the thesis fitted K.
        type: array
        items: {enum: [K0, B0]}
        minItems: 1
        uniqueItems: true
        default: [K0]
      bounds:
        description: >
          Search range [lower, upper] per constant, SI units; constants not named keep the
          defaults of humanjoint.paradigms.nmm.constants.DEFAULT_BOUNDS (K0 [-50, 100], B0 [0, 10], G [0.25, 40], ...).
        type: object
        default: {}
        additionalProperties: false
        propertyNames: {$ref: "#/$defs/fittable"}
        patternProperties:
          "^.*$": {$ref: "#/$defs/range"}

  sensitivity:
    description: One-factor-at-a-time sweeps of the SSE on disturbance trials (thesis Section 3.2).
    type: object
    default: {}
    additionalProperties: false
    properties:
      trials:
        description: Disturbance trials to sweep (config/config.yaml names S2 trial 2, the thesis's choice).
        type: array
        items: {$ref: "#/$defs/trial_ref"}
        default: []
      gain:
        allOf: [{$ref: "#/$defs/sweep"}]
        description: "control gain G [-] (Section 3.2.1)"
        default: {min: 0.25, max: 40.0, n: 100, spacing: log}
      damping:
        allOf: [{$ref: "#/$defs/sweep"}]
        description: "damping B [N m s/rad] (Section 3.2.2)"
        default: {min: 0.05, max: 2.0, n: 100, spacing: log}
      stiffness:
        allOf: [{$ref: "#/$defs/sweep"}]
        description: "constant stiffness K [N m/rad] (Section 3.2.3)"
        default: {min: -1.0, max: 20.0, n: 106, spacing: linear}

  figures:
    description: Which data the thesis figures show. Without a choice, the first subject that has such trials.
    type: object
    default: {}
    additionalProperties: false
    properties:
      step_subject:
        description: "Fig. 2.5: the subject whose step trials are shown"
        type: string
        pattern: "^[A-Za-z0-9_-]+$"
      disturbance_trial:
        allOf: [{$ref: "#/$defs/trial_ref"}]
        description: "Figs 2.6, 2.7: the disturbance trial shown (thesis: subject 2, trial 1)"
      profile_trial:
        allOf: [{$ref: "#/$defs/trial_ref"}]
        description: "Figs 4.1, 4.2: the disturbance trial whose optimized profile is shown (thesis: subject 2, trial 2)"

  synthetic:
    description: The virtual rig shared by all synthetic subjects (seed, excitation, noise).
    type: object
    default: {}
    additionalProperties: false
    properties:
      seed: {type: integer, minimum: 0, default: 20140501}
      rate_hz: {type: number, minimum: 50, default: 1000.0}
      disturbance_duration_s: {$ref: "#/$defs/positive", default: 20.0}
      disturbance_band_hz: {$ref: "#/$defs/band", default: [0.1, 2.0]}
      disturbance_components: {type: integer, minimum: 1, default: 20}
      disturbance_peak_nm: {$ref: "#/$defs/positive", default: 1.2}
      step_duration_s: {$ref: "#/$defs/positive", default: 4.0}
      step_onset_s: {$ref: "#/$defs/band", default: [0.8, 1.5]}
      step_amplitude_deg: {$ref: "#/$defs/band", default: [10.0, 30.0]}
      transient_amplitude: {type: number, minimum: 0, default: 6.0}
      transient_decay_s: {$ref: "#/$defs/positive", default: 1.0}
      transient_frequency_hz: {type: number, minimum: 0, default: 1.1}
      law_delay_s: {$ref: "#/$defs/positive", default: 0.02}
      noise:
        type: object
        default: {}
        additionalProperties: false
        properties:
          encoder_counts_per_rev: {type: integer, minimum: 16, default: 4096}
          theta_sd_rad: {type: number, minimum: 0, default: 0.0003}
          torque_sd_nm: {type: number, minimum: 0, default: 0.003}
          motor_noise_sd_nm: {type: number, minimum: 0, default: 0.01}
          motor_noise_band_hz: {$ref: "#/$defs/band", default: [0.3, 5.0]}

  cohort:
    description: >
      Virtual subjects added to `subjects`, each a copy of one synthetic
      template subject (cost-growth runs; config/README.md). None by default.
    type: object
    default: {}
    additionalProperties: false
    properties:
      clones: {type: integer, minimum: 0, maximum: 999, default: 0, description: "how many copies to add"}
      template: {type: string, default: S1, description: "the synthetic subject they copy"}
      prefix:
        type: string
        pattern: "^[A-Za-z][A-Za-z0-9_-]*$"
        default: V
        description: "names of the copies: prefix + number, e.g. V01"

  profiles:
    description: Optimized k(t) and B profiles per disturbance trial (thesis Chapter 4).
    type: object
    default: {}
    additionalProperties: false
    properties:
      methods:
        type: array
        minItems: 1
        uniqueItems: true
        items: {x-registry: profile_method}
        x-registry-default: profile_method
        description: "interval = 1 s intervals in sequence (thesis 4.2.1); full = whole trial; interval_slsqp = finite-difference SLSQP baseline"
      analysis_s: {$ref: "#/$defs/positive", default: 20.0, description: "seconds of each trial fitted"}
      k_bounds:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        default: [-50.0, 100.0]
        description: "stiffness bounds [N m/rad] (Eq. 4.3)"
      dk_max: {$ref: "#/$defs/positive", default: 200.0, description: "k' [N m/rad] (Eq. 4.4)"}
      ddk_max: {$ref: "#/$defs/positive", default: 2.0, description: "k'' [N m/rad] (Eq. 4.9)"}
      interval_s: {$ref: "#/$defs/positive", default: 1.0, description: "interval length [s] (4.2.1, Eq. 4.15)"}
      optimize_damping: {type: boolean, default: true, description: "optimize B per interval (4.5)"}
      B_bounds:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        minItems: 2
        maxItems: 2
        default: [0.02, 2.0]
        description: "damping bounds [N m s/rad]"
      solver:
        type: object
        default: {}
        description: >
          Gauss-Newton settings of every profile method; a method's own under its name (interval, full, ...).
          The keys are the settings the methods' constructors take (x-registry-settings).
        x-registry-settings:
          registry: profile_method
          shared: true
          exclude: [constraints]
          defaults: [max_iter, rtol, atol, min_damping, damping_floor, reuse_tol, max_reuse, qp_backend]
          refine:
            max_iter: {minimum: 1, description: "Gauss-Newton iterations allowed per window"}
            rtol: {exclusiveMinimum: 0, exclusiveMaximum: 1, description: "stop when an iteration lowers the SSE by less than this fraction of itself"}
            atol: {exclusiveMinimum: 0, exclusiveMaximum: 1, description: "... or by less than this fraction of the constant-stiffness SSE"}
            min_damping: {exclusiveMinimum: 0, exclusiveMaximum: 1}
            damping_floor: {exclusiveMinimum: 0, exclusiveMaximum: 1}
            h: {exclusiveMinimum: 0, description: "simulation step of the NMM inside the fit [s]"}
            reuse_tol: {exclusiveMinimum: 0, exclusiveMaximum: 1, description: "keep the Jacobian while the model predicted the last step within this"}
            max_reuse: {minimum: 0, description: "... for at most this many steps in a row"}
            exact_qp: {description: "solve every step's QP exactly"}
            qp_backend: {x-registry: qp_backend, description: "who solves each step's QP (active_set, or a qpsolvers library)"}
      regularization:
        type: object
        default: {}
        description: >
          How closely each profile is fitted to its trial: the method, and a block of settings per method
          under its name (x-registry-settings: what each method's constructor takes).
        x-registry-settings:
          registry: profile_regularization
          refine:
            knot_steps: {minimum: 1}
            torque_knot_steps: {minimum: 1}
            torque: {enum: [subject, trial]}
            torque_sd: {exclusiveMinimum: 0}
            level: {exclusiveMinimum: 0, exclusiveMaximum: 1}
            hyper_tol: {exclusiveMinimum: 0, exclusiveMaximum: 1}
            hyper_steps: {minimum: 1}
        properties:
          method: {x-registry: profile_regularization, x-registry-default: profile_regularization}
      recovery_min_abs_theta_rad:
        type: number
        minimum: 0
        default: 0.05
        description: "k(t) is compared with the synthetic truth only where |theta| >= this [rad]; profiles without a band mark smaller |theta| not identifiable"
      recovery_skip_s:
        type: number
        minimum: 0
        default: 1.0
        description: "... and after this many seconds [s]"
      controller:
        enum: [step, joint]
        default: step
        description: "step: the NMM constants fitted on the step trials; joint: refitted with the profiles, a round kept while held-out disturbance trials are predicted better and the step trials no worse (docs/methods/controller.md)"
      controller_joint:
        type: object
        default: {}
        additionalProperties: false
        description: "settings of profiles.controller: joint (humanjoint/paradigms/nmm/controller.py)"
        properties:
          method: {x-registry: profile_method, default: interval, description: "profile method of the rounds"}
          max_iter: {type: integer, minimum: 1, default: 3, description: "rounds of profiles and controller at most"}
          min_gain: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.01, description: "a round is kept when it lowers the held-out SSE by more than this fraction"}
          use_steps: {type: boolean, default: true, description: "refit the step trials too (K0 held)"}
          candidates:
            type: array
            items: {enum: [G, Kp, Ki, Kd, tau_p, tau_v, w_p, w_v]}
            minItems: 1
            uniqueItems: true
            description: "constants the identifiability check may free, in order (default tau_p w_p Kp Kd Ki tau_v w_v G)"
          delay_rounds: {type: integer, minimum: 1, default: 20, description: "delay search / gradient fit alternations per refit at most"}
          failed_profile: {enum: [retry, drop], default: retry, description: "a training trial whose profile fails in a round: retried with the other profile method (left out if that fails too), or left out of that round's profile-held refit"}
          step_guard: {type: boolean, default: true, description: "a round is kept only if it raises the step trials' SSE (those of step_split) by at most step_tolerance of round 0's"}
          step_split: {type: boolean, default: false, description: "with step_guard: every other step trial held out of the refit (true), or all in the refit and all judged (false)"}
          step_tolerance: {type: number, minimum: 0, default: 0.0, description: "the fraction of round 0's held-out step SSE a round may add"}
          criterion: {enum: [heldout_sse, likelihood], default: heldout_sse, description: "heldout_sse: rounds judged by held-out constant-stiffness SSE; likelihood: the constants that maximize the profiles' restricted likelihood, judged on the held-out trials' (docs/methods/controller.md)"}
          max_evals: {type: integer, minimum: 10, default: 160, description: "likelihood: profile evaluations of the training trials at most"}
          likelihood_steps: {type: boolean, default: true, description: "likelihood: add the step trials' likelihood (K0, B0 refitted under each controller)"}
      recovery_targets:
        description: >
          What a profile must recover of a synthetic subject's k(t), the same for every paradigm: on every sample
          after recovery_skip_s (humanjoint/profiles/targets.py; docs/methods/recovery.md)
        type: object
        default: {}
        additionalProperties: false
        properties:
          method: {type: string, default: full, description: "the profile method scored"}
          corr_min: {type: number, minimum: -1, maximum: 1, default: 0.95, description: "least Pearson correlation with the true k"}
          rms_over_sd_max: {type: number, minimum: 0, default: 0.25, description: "greatest RMS error / SD of the true k"}
          coverage:
            $ref: "#/$defs/range"
            default: [0.90, 0.98]
            description: "the share of samples whose true k lies in the 95 % band, [least, greatest]"

  position:
    description: >
      Imposed-position trials (task position; docs/model.md, "Imposed-position trials"): their analysis grid and
      rules, the impedance fit, the k(t)/B profiles, the laws and figures.
    type: object
    default: {}
    additionalProperties: false
    properties:
      analysis:
        type: object
        default: {}
        additionalProperties: false
        properties:
          rate_hz: {type: number, minimum: 50, default: 200.0, description: "analysis rate [Hz]"}
          cutoff_ratio: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.2, description: "low-pass cut-off / analysis rate"}
          order: {type: integer, minimum: 1, maximum: 8, default: 4}
          theta_op_cutoff_hz: {$ref: "#/$defs/positive", default: 0.5, description: "theta_op = theta low-passed here when a trial has no target [Hz]"}
          min_perturbation_snr: {$ref: "#/$defs/positive", default: 10.0, description: "perturbation / noise power in the perturbation band"}
          max_target_share: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5, description: "largest share of the angle's fast part a target may follow"}
      limits:
        type: object
        default: {}
        additionalProperties: false
        properties:
          min_rate_hz: {type: number, minimum: 50, default: 200.0}
          max_abs_torque_nm: {$ref: "#/$defs/positive", default: 300.0}
          min_duration_s: {type: number, minimum: 0, default: 5.0}
      constant:
        type: object
        default: {}
        additionalProperties: false
        properties:
          inertia: {enum: [subject, trial], default: subject, description: "one I per subject (fitted on all its position trials) or per trial"}
          reflex: {enum: [auto, true, false], default: auto, description: "the reflex pathway (delay, natural frequency, damping, gains per trial): auto decides per trial by the held-out torque VAF and whether its delay is identified (humanjoint/paradigms/impedance/reflex_decision.py), true or false states it"}
      profiles:
        type: object
        default: {}
        additionalProperties: false
        properties:
          methods:
            type: array
            minItems: 1
            uniqueItems: true
            items: {x-registry: position_profile_method}
            x-registry-default: position_profile_method
          k_bounds: {$ref: "#/$defs/range", default: [0.0, 1000.0], description: "stiffness bounds [N m/rad]"}
          B_bounds: {$ref: "#/$defs/range", default: [0.0, 20.0], description: "damping bounds [N m s/rad]"}
          optimize_damping: {type: boolean, default: true}
          regularization:
            type: object
            default: {}
            description: "the choice of the smoothness weight, and a block of settings per method under its name"
            x-registry-settings:
              registry: position_regularization
              refine:
                tol: {exclusiveMinimum: 0}
                noise_scale: {exclusiveMinimum: 0}
                weight: {exclusiveMinimum: 0, description: "lambda / mean(p^2)"}
                noise: {enum: [measured, measured_degree, operating_point, null]}
                band: {enum: [long_run, white]}
            properties:
              method: {x-registry: position_regularization, x-registry-default: position_regularization}
      laws:
        type: object
        default: {}
        additionalProperties: false
        properties:
          max_factors: {type: integer, minimum: 1, maximum: 5, default: 4}
          max_power: {type: integer, minimum: 1, maximum: 6, default: 3}
          max_degree: {type: integer, minimum: 1, maximum: 8, default: 4}
          profile_method: {x-registry: position_profile_method, default: full, description: "the profile screened"}
          samples: {enum: [all, band], default: all, description: "screened samples: all of them, or those with a band weighted by 1/width^2 (humanjoint/laws/samples.py)"}
          skip_s: {type: number, minimum: 0, default: 1.0, description: "seconds of each trial the screen skips"}
          stride_s: {$ref: "#/$defs/positive", default: 0.02, description: "one screened sample per this [s] of those the rule keeps"}
          signals: {type: array, minItems: 1, uniqueItems: true, items: {enum: [theta, theta_op, omega, alpha, T0]}, description: "the signals the library's terms read (default all)"}
          decide:
            description: "libraries weighed against the stated one by held-out prediction on the torque (humanjoint/laws/position_decision.py; decisions.csv)"
            type: object
            default: {}
            additionalProperties: false
            properties:
              signals: {type: array, items: {type: array, minItems: 1, uniqueItems: true, items: {enum: [theta, theta_op, omega, alpha, T0]}}, description: "other signal sets of the library"}
      figures:
        type: object
        default: {}
        additionalProperties: false
        properties:
          trial: {allOf: [{$ref: "#/$defs/trial_ref"}], description: "the position trial the single-trial figures show"}

  models:
    description: >
      Predictive stiffness models to fit (docs/data-formats.md, "Adding a subject", thesis Table 5.1), each with its
      training disturbance trials. Every model is evaluated on every disturbance trial of
      every subject. config/config.yaml names the thesis's three; none when absent.
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [train]
      properties:
        task: {enum: [disturbance, position], default: disturbance, description: "the task of its trials"}
        train:
          description: The trials of its task the law is fitted on (SSE summed over them).
          type: array
          minItems: 1
          items: {$ref: "#/$defs/trial_ref"}
        description: {type: string, description: "free text, reported nowhere but here"}

  laws:
    description: How a model's law is found (thesis Chapter 5; humanjoint/laws).
    type: object
    default: {}
    additionalProperties: false
    properties:
      library:
        description: Candidate terms (docs/model.md, "The predictive stiffness law").
        type: object
        default: {}
        additionalProperties: false
        properties:
          signals:
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [theta, omega, alpha, D, dD, ddD, err]}
            default: [theta, omega, alpha, D, dD, ddD, err]
            description: "signals the terms may use"
          max_factors: {type: integer, minimum: 1, maximum: 7, default: 4, description: "most distinct signals in a term"}
          max_power: {type: integer, minimum: 1, maximum: 6, default: 3, description: "highest power of one signal"}
          max_degree: {type: integer, minimum: 1, maximum: 8, default: 4, description: "highest total degree"}
      screen:
        description: >
          Eq. 5.1, the optimized k(t) fitted on the library: the method, the settings of every screen
          method (one block for the method chosen and those a study compares; x-registry-settings), the
          screened samples.
        type: object
        default: {}
        additionalProperties: false
        x-registry-settings: {registry: screen, layout: flat, exclude: [keep_constant]}
        properties:
          method: {x-registry: screen, x-registry-default: screen, description: "the selection method (docs/methods/chapter5.md: forward, stepwise, lasso, lasso_path, stlsq, sr3, ssr, frols)"}
          rule: {enum: [cv, bic_ess, bic, aic], default: cv, description: "path screens: the size rule (blocked cross-validation with the one-SE rule, or an information criterion)"}
          criterion: {enum: [bic, aic], default: bic, description: "stepwise and lasso: the criterion that stops them"}
          max_terms: {type: [integer, "null"], minimum: 1, maximum: 60, default: null, description: "a cap on the terms weighed, constant included (null: the data decide)"}
          n_alphas: {type: integer, minimum: 2, maximum: 200, description: "lasso, lasso_path: penalties on the path"}
          alpha_min_ratio: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "lasso, lasso_path: smallest penalty / largest"}
          n_thresholds: {type: integer, minimum: 2, maximum: 200, description: "stlsq, sr3: thresholds on the grid"}
          threshold_min_ratio: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, description: "stlsq, sr3: smallest threshold / largest"}
          profile_method: {x-registry: profile_method, default: full, description: "the Chapter 4 profile screened; must be in profiles.methods"}
          min_abs_theta_rad: {type: number, minimum: 0, default: 0.05, description: "screen only samples with |theta| >= this [rad]"}
          skip_s: {type: number, minimum: 0, default: 3.0, description: "and not the first seconds of a trial [s]"}
          samples: {enum: [abs_theta, identifiable, band, all], default: identifiable, description: "screened samples (humanjoint/laws/samples.py): |theta| >= min_abs_theta_rad, where the profile's band says k is identifiable (its identifiable column), every sample with a band weighted by 1/width^2, or every sample"}
          decide:
            description: "alternatives of skip_s and samples weighed by held-out prediction before the screen (humanjoint/laws/sample_decision.py; decisions.csv); an empty list or {}: as stated"
            type: object
            default: {}
            additionalProperties: false
            properties:
              skip_s: {type: array, items: {type: number, minimum: 0}, description: "skip_s values weighed besides the stated one [s]"}
              samples: {type: array, items: {enum: [abs_theta, identifiable, band, all]}, description: "sample rules weighed besides the stated one"}
      prune:
        description: Eq. 5.2, the 3 % rule.
        type: object
        default: {}
        additionalProperties: false
        x-registry-settings: {registry: selector, layout: flat, exclude: [protected]}
        properties:
          method: {x-registry: selector, x-registry-default: selector, description: "how the refitted law is cut (three_percent: Eq. 5.2)"}
          threshold: {type: number, minimum: 0, exclusiveMaximum: 1, default: 0.03, description: "smallest mean relative SSE increase that keeps a term"}
          keep_constant: {type: boolean, default: true, description: "never drop the constant term"}
      se:
        type: object
        default: {}
        description: >
          How the standard errors of the law's coefficients (the screen's and the closed-loop refit's) and of
          the freed controller constants allow for autocorrelated residuals (docs/methods/standard-errors.md):
          the method, and a block of settings per method under its name (x-registry-settings).
        x-registry-settings: {registry: standard_error}
        properties:
          method: {x-registry: standard_error, x-registry-default: standard_error}
      refit:
        description: The closed-loop refit (scipy least_squares, finite differences).
        type: object
        default: {}
        additionalProperties: false
        properties:
          nfev_per_term: {type: integer, minimum: 1, default: 40, description: "residual evaluations allowed per coefficient"}
      controller:
        description: >
          After the 3 % rule, the law refitted together with its subject's controller constants on the
          training disturbance trials and the subject's step trials (docs/methods/chapter2-3.md).
        type: object
        default: {}
        additionalProperties: false
        properties:
          free:
            description: "auto: those of B0, G, w_p, tau_p, tau_v, Ki, Kp the identifiability check admits; or a list; [] for none"
            oneOf:
              - {const: auto}
              - {type: array, uniqueItems: true, items: {$ref: "#/$defs/fittable"}}
            default: auto
          skip_s: {type: number, minimum: 0, description: "seconds of each disturbance trial left out of the fitted SSE (default laws.screen.skip_s)"}
          decide:
            description: >
              true: none, auto and a listed `free` weighed by held-out prediction (leave one training trial
              out, or held-out stretches of a single one), the simplest within one SE of the best
              (docs/methods/decisions.md, results/models/{model}/decisions.csv); false: `free` as stated
            type: boolean
            default: true
          bounds:
            type: object
            default: {}
            additionalProperties: false
            propertyNames: {$ref: "#/$defs/fittable"}
            patternProperties:
              "^.*$": {$ref: "#/$defs/range"}
      robustness:
        description: "The robustness target: the law found again under other caps and sample filters (results/laws/robustness.csv; not in the default build)."
        type: object
        default: {}
        additionalProperties: false
        properties:
          max_terms: {type: array, items: {type: [integer, "null"]}, default: [12, 16, 20, null]}
          filters:
            description: "[rule, skip_s] pairs tried: rule a |theta| threshold [rad] (samples: abs_theta) or a sample rule (identifiable, band)"
            type: array
            items:
              type: array
              minItems: 2
              maxItems: 2
              prefixItems: [{oneOf: [{type: number, minimum: 0}, {enum: [identifiable, band]}]}, {type: number, minimum: 0}]
            default: [[identifiable, 1.0], [identifiable, 5.0], [band, 3.0], [0.05, 3.0], [0.0, 3.0], [0.1, 3.0]]
      comparison:
        description: The method-comparison target (results/laws/comparison.csv; not in the default build).
        type: object
        default: {}
        additionalProperties: false
        properties:
          methods:
            description: "method:rule pairs compared (rule ignored by stepwise and lasso)"
            type: array
            items: {type: string, pattern: "^[a-z_0-9]+(:[a-z_]+)?$"}
            default: ["stepwise", "lasso", "forward:cv", "forward:bic_ess", "lasso_path:cv", "stlsq:cv", "sr3:cv", "ssr:cv", "frols:cv"]
          models:
            description: "models compared (default: every model trained on a synthetic subject)"
            type: array
            items: {type: string}
      thesis_models:
        description: >
          Which model plays each thesis role: model1 (Table/Fig 5.2), model2 (5.3), combined
          (5.4, and the law of Figs 5.5, 5.6). A role not given is played by the model of
          the same name, if there is one.
        type: object
        default: {}
        additionalProperties: false
        properties:
          model1: {type: string}
          model2: {type: string}
          combined: {type: string}
      other_subject_trial:
        allOf: [{$ref: "#/$defs/trial_ref"}]
        description: >
          Fig. 5.6: a disturbance trial of a subject the combined law was not trained on
          (default: the first such trial).

  validation:
    description: Laws on trials and subjects they were not fitted on; general vs subject-specific terms.
    type: object
    default: {}
    additionalProperties: false
    properties:
      strategies:
        type: array
        minItems: 1
        uniqueItems: true
        items: {x-registry: validation_strategy}
        x-registry-default: validation_strategy
        description: "the strategies run (humanjoint/validation/strategies.py); each paradigm runs those it has"
      max_train: {type: integer, minimum: 1, default: 3, description: "trials each leave-one-out refit uses"}
      refit_constants_free:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [G, B0, Kp, Kd]}
        default: [G, B0]
      mixed_model: {type: string, default: combined, description: "the model whose terms the mixed model tests"}
      mixed_stride: {type: integer, minimum: 1, default: 5}
      mixed_min_abs_theta_rad: {type: number, minimum: 0, default: 0.05}
      mixed_skip_s: {type: number, minimum: 0, default: 3.0}
      mixed_samples: {enum: [abs_theta, identifiable], default: abs_theta, description: "as laws.screen.samples"}
      mixed_alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01}
      mixed_relevance: {type: number, minimum: 0, default: 0.25, description: "a subject-specific term's coefficients differ by more than this fraction of the larger magnitude"}
      mixed_relevance_sensitivity: {type: array, items: {type: number, minimum: 0}, default: [0.0, 0.1, 0.25, 0.5]}

  bench:
    description: The motor bench of thesis Chapter 6, simulated.
    type: object
    default: {}
    additionalProperties: false
    properties:
      law_model: {type: string, default: combined, description: "the model (key of models) whose law the bench runs"}
      constant_k: {type: number, default: 1.2, description: "constant stiffness compared [N m/rad]"}
      step_deg: {type: number, default: 20.0}
      step_t_end: {$ref: "#/$defs/positive", default: 5.0}
      speed: {type: number, default: 0.2, description: "set-point rotation [rad/s]"}
      amplitude: {type: number, default: 0.4, description: "rubber-band torque amplitude [N m] (Eq. 6.2)"}
      rotation_t_end: {$ref: "#/$defs/positive", default: 30.0}
      motor:
        type: object
        default: {}
        additionalProperties: false
        properties:
          J: {$ref: "#/$defs/positive", default: 2.0e-3}
          B: {type: number, minimum: 0, default: 1.0e-3}
          P: {type: number, minimum: 0, default: 0.8}
          D: {type: number, minimum: 0, default: 0.6}
          control_gain: {type: number, minimum: 0, default: 7.5}
          law_gain: {type: number, minimum: 0, default: 1.0}
          h: {type: number, exclusiveMinimum: 0, maximum: 0.001, default: 1.0e-4}
      replay: {type: boolean, default: true, description: "also replay the law model's first training trial's torque on the bench"}
      actuator:
        description: A variable-stiffness actuator in place of the software spring (docs/robot.md).
        type: object
        default: {}
        additionalProperties: false
        properties:
          k_min: {type: number, minimum: 0, default: 1.1111111111, description: "least stiffness [N m/rad] (>= 0)"}
          k_max: {$ref: "#/$defs/positive", default: 100.0, description: "greatest stiffness [N m/rad]"}
          rate: {$ref: "#/$defs/positive", default: 200.0, description: "largest |dk/dt| [N m/rad/s]"}
          thesis_law: {type: boolean, default: true, description: "also run the thesis's Table 5.4 law"}
          refit_max_iter: {type: integer, minimum: 1, default: 200, description: "SLSQP iterations of the refit with k >= k_min"}
      blend:
        description: The law blended with its constant term, k = c_0 + g sum c_j phi_j (thesis 7.2.3).
        type: object
        default: {}
        additionalProperties: false
        properties:
          gains: {type: array, minItems: 1, items: {type: number, minimum: 0, maximum: 1}, default: [0.0, 0.25, 0.5, 0.75, 1.0]}
          light_curtain_on_s: {type: number, minimum: 0, default: 5.0, description: "g switches 0 -> 1 [s]"}
          light_curtain_off_s: {type: number, minimum: 0, default: 15.0, description: "g switches 1 -> 0 [s]"}
          ramp_s: {type: number, minimum: 0, default: 0.0, description: "length of each switch of g [s]"}
      terms:
        type: object
        default: {}
        additionalProperties: false
        properties:
          scales: {type: array, minItems: 1, items: {type: number}, default: [0.0, 0.5, 1.5], description: "factors each coefficient is scaled by"}
      rate:
        type: object
        default: {}
        additionalProperties: false
        properties:
          periods_s: {type: array, minItems: 1, items: {$ref: "#/$defs/positive"}, default: [0.001, 0.02], description: "law update periods compared [s]"}

  subjects:
    description: >
      One entry per subject (docs/data-formats.md, "Adding a subject"). A real subject names its raw_dir;
      a synthetic one carries its ground truth under `synthetic`.
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      properties:
        height_m: {type: number, minimum: 0.5, maximum: 2.5, description: "body height [m]; needed with step or disturbance trials"}
        mass_kg: {type: number, minimum: 10, maximum: 300, description: "body mass [kg]; needed with step or disturbance trials"}
        age: {type: number, minimum: 0, maximum: 130, description: "age [years], optional"}
        raw_dir: {type: string, minLength: 1, description: "folder with {task}/trialNN.csv (or any suffix of a raw reader: docs/data-formats.md, Readers)"}
        nmm: {$ref: "#/$defs/nmm_constants"}
        joint: {type: string, pattern: "^[a-z_]+$", default: elbow, description: "the joint the trials record (elbow, ankle, ...)"}
        torque_sign:
          enum: [1, -1]
          default: 1
          description: "-1 for a rig that records the joint's reaction torque: the torque is negated on reading"
        cycle_s:
          oneOf: [{$ref: "#/$defs/positive"}, {const: file}]
          description: >
            period [s] of a movement its position trials repeat: each such trial also gets k, B and T0 over the
            cycle phase (docs/methods/position.md, "Movement cycles"); cycles are counted from the trial's t = 0.
            `file`: the cycles the trial file marks (a cycle_start column, or samples x cycles matrices)
        trial_cycle_s:
          description: "per position trial number, its cycle period [s] or `file`, e.g. {1: 1.5}; overrides cycle_s for that trial"
          type: object
          propertyNames: {pattern: "^[0-9]{1,2}$"}
          additionalProperties:
            oneOf: [{$ref: "#/$defs/positive"}, {const: file}]
        trial_cycle_starts_s:
          description: >
            per position trial number, the times [s since its first sample] at which its cycles start, the last one
            ending the last cycle, e.g. {1: [0.0, 1.42, 2.95, 4.40]}; overrides cycle_s and trial_cycle_s for that trial
          type: object
          propertyNames: {pattern: "^[0-9]{1,2}$"}
          additionalProperties: {type: array, minItems: 2, items: {type: number, minimum: 0}}
        rate_hz:
          $ref: "#/$defs/positive"
          description: >
            sample rate [Hz] of its position .mat files that hold one samples x cycles matrix per signal and no
            time_s (docs/data-formats.md, "Movement cycles in the file")
        trial_rate_hz:
          description: "per position trial number, the rate [Hz] of its file of cycle matrices; overrides rate_hz"
          type: object
          propertyNames: {pattern: "^[0-9]{1,2}$"}
          additionalProperties: {$ref: "#/$defs/positive"}
        channels:
          description: >
            The file's names for the raw format's columns (CSV columns, .mat variables, nldat channels), e.g.
            {theta_rad: pos1, torque_nm: tq1}; the same for every task of the subject.
          type: object
          additionalProperties: false
          properties:
            time_s: {type: string, minLength: 1}
            theta_rad: {type: string, minLength: 1}
            theta_deg: {type: string, minLength: 1}
            torque_nm: {type: string, minLength: 1}
            target_rad: {type: string, minLength: 1}
            target_deg: {type: string, minLength: 1}
        recordings:
          description: >
            Trials held as NLID toolbox nldat objects in one .mat file, per task: the file (relative to raw_dir)
            and its objects in trial order (trial01 first), e.g. {position: {file: original/data.mat, objects: [z_pf, z_df]}}.
          type: object
          additionalProperties: false
          propertyNames: {enum: [step, disturbance, position]}
          patternProperties:
            "^.*$":
              type: object
              additionalProperties: false
              required: [file, objects]
              properties:
                file: {type: string, minLength: 1}
                objects: {type: array, minItems: 1, maxItems: 99, uniqueItems: true, items: {type: string, minLength: 1}}
                url: {type: string, pattern: "^(https?|file)://", description: "where the file is published: rule fetch_raw downloads it to raw_dir/file when it is not there (needs sha256)"}
                sha256: {type: string, pattern: "^[0-9a-fA-F]{64}$", description: "the file's SHA-256: a download (or a file already there) must match it"}
              dependentRequired: {url: [sha256]}
        synthetic:
          description: Ground truth of a synthetic subject; read only by the generator and recovery reports.
          type: object
          additionalProperties: false
          required: [trials]
          properties:
            trials:
              type: object
              additionalProperties: false
              minProperties: 1
              properties:
                step: {type: integer, minimum: 0, maximum: 99}
                disturbance: {type: integer, minimum: 0, maximum: 99}
                position: {type: integer, minimum: 0, maximum: 99}
            position:
              description: >
                Ground truth of synthetic position trials (humanjoint/synth/position.py PositionTruth): stiffness
                shape over the operating angle, inertia, damping, background torque, reflex, movement, noise.
              type: object
              additionalProperties: false
              properties:
                stiffness:
                  type: object
                  additionalProperties: false
                  required: [shape]
                  properties:
                    shape: {enum: [exponential, polynomial, cycle, ramp], description: "what k follows (humanjoint/synth/position.py)"}
                    k0: {type: number, description: "exponential: k at theta_op = 0; ramp: k at T0 = 0 [N m/rad]"}
                    rate: {type: number}
                    coefficients: {type: array, items: {type: number}, minItems: 1}
                    k_low: {type: number, description: "cycle: least k in a cycle [N m/rad]"}
                    k_high: {type: number, description: "cycle: greatest k in a cycle [N m/rad]"}
                    cycle_s: {$ref: "#/$defs/positive", description: "cycle: the period k repeats with [s]"}
                    gain: {type: number, description: "ramp: dk/dT0 [1/rad]"}
                    T0_nm: {$ref: "#/$defs/range", description: "ramp: background torque at the trial's start and end [N m]"}
                inertia: {$ref: "#/$defs/positive"}
                damping: {type: number, minimum: 0}
                background_nm: {$ref: "#/$defs/range"}
                reflex_gain: {type: number}
                reflex_delay_s: {type: number, minimum: 0}
                reflex_tau_s: {$ref: "#/$defs/positive"}
                reflex_wn_hz: {$ref: "#/$defs/positive"}
                reflex_zeta: {$ref: "#/$defs/positive"}
                angles_rad: {type: array, items: {type: number}, minItems: 1}
                angle_order: {enum: [shuffled, as_given], default: shuffled}
                hold_s: {$ref: "#/$defs/positive"}
                ramp_s: {$ref: "#/$defs/positive"}
                perturbation_rad: {$ref: "#/$defs/positive"}
                switch_s: {$ref: "#/$defs/positive"}
                actuator_hz: {$ref: "#/$defs/positive"}
                theta_sd_rad: {type: number, minimum: 0}
                torque_sd_nm: {type: number, minimum: 0}
                rate_hz: {type: number, minimum: 200}
                length_s: {$ref: "#/$defs/positive", description: "trial length [s]; default one hold and one ramp per angle"}
            nmm: {$ref: "#/$defs/nmm_constants"}
            law: {$ref: "#/$defs/law"}
            transient_scale: {type: number, minimum: 0}
            angle_unit: {enum: [rad, deg]}
      anyOf:
        - required: [raw_dir]
        - required: [synthetic]

required: [subjects]
