$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the humanjoint workflow. config/README.md explains each key
  for users; this schema is checked when the workflow loads.
type: object

$defs:
  positive: {type: number, exclusiveMinimum: 0}
  band:
    type: array
    items: {type: number, minimum: 0}
    minItems: 2
    maxItems: 2
  nmm_constants:
    description: NMM constants (MODEL.md names and units); missing ones take MODEL.md defaults.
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
  law:
    description: A stiffness law, term name -> coefficient in SI units (MODEL.md term names).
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
        description: "simulation step [s], at most 5 ms (MODEL.md)"
      filter:
        description: Zero-phase Butterworth low-pass used for anti-aliasing and derivatives.
        type: object
        default: {}
        additionalProperties: false
        properties:
          cutoff_hz: {$ref: "#/$defs/positive", default: 10.0}
          order: {type: integer, minimum: 1, maximum: 8, default: 4}
      limits:
        description: Raw-data validation limits (CONTRACT §2).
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

  subjects:
    description: >
      One entry per subject (CONTRACT §3). A real subject names its raw_dir;
      a synthetic one carries its ground truth under `synthetic`.
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [height_m, mass_kg]
      properties:
        height_m: {type: number, minimum: 0.5, maximum: 2.5, description: "body height [m]"}
        mass_kg: {type: number, minimum: 10, maximum: 300, description: "body mass [kg]"}
        age: {type: number, minimum: 0, maximum: 130, description: "age [years], optional"}
        raw_dir: {type: string, minLength: 1, description: "folder with {task}/trialNN.csv|mat"}
        nmm: {$ref: "#/$defs/nmm_constants"}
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
            nmm: {$ref: "#/$defs/nmm_constants"}
            law: {$ref: "#/$defs/law"}
            transient_scale: {type: number, minimum: 0}
            angle_unit: {enum: [rad, deg]}
      anyOf:
        - required: [raw_dir]
        - required: [synthetic]

required: [subjects]
