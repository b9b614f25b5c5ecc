# Four synthetic subjects the law stage was never tuned on, added by config to the default cohort:
#
#   snakemake --cores 2 --configfile config/config.yaml config/examples/new_subjects.yaml
#   snakemake --cores 2 results/laws/comparison.csv --configfile config/config.yaml config/examples/new_subjects.yaml
#
# Each has its own controller: feedback delays, channel weights and PID gains 15-50 % away from
# the model's defaults (docs/model.md). C1-C3 have hidden laws of other term structures than S1's or
# S2's; X2 has S2's terms with other coefficients, so that a model trained on S2 can be refitted to it
# (validation strategies refit_law and refit_subject, docs/methods/validation.md). Models c1-c3 are
# trained on two disturbance trials each; only the recovery report and the comparison read the laws below.
subjects:
  C1:
    height_m: 1.78
    mass_kg: 80
    synthetic:
      trials: {step: 6, disturbance: 8}
      nmm: {K0: 1.4, B0: 0.30, G: 1.0, Kp: 7.5, Ki: 6.0, Kd: 0.8, tau_p: 0.12, tau_v: 0.42, w_p: 0.65, w_v: 0.30}
      law: {"1": 2.0, "D*theta": 2.5, "omega^2": 0.4, "dD*theta": 0.3}
  C2:
    height_m: 1.65
    mass_kg: 60
    synthetic:
      trials: {step: 6, disturbance: 8}
      nmm: {K0: 1.1, B0: 0.22, G: 1.0, Kp: 4.5, Ki: 10.0, Kd: 0.45, tau_p: 0.18, tau_v: 0.28, w_p: 0.90, w_v: 0.15}
      law: {"1": 1.4, "theta^2": 4.0, "D*omega": 0.6, "alpha": 0.02}
  C3:
    height_m: 1.84
    mass_kg: 90
    synthetic:
      trials: {step: 6, disturbance: 8}
      nmm: {K0: 1.6, B0: 0.35, G: 1.0, Kp: 8.0, Ki: 9.0, Kd: 0.9, tau_p: 0.17, tau_v: 0.45, w_p: 0.70, w_v: 0.25}
      law: {"1": 2.2, "D^2": 1.5, "dD*omega": 0.2, "omega*theta": -0.5}
  X2:
    height_m: 1.70
    mass_kg: 66
    synthetic:
      trials: {step: 6, disturbance: 8}
      nmm: {K0: 1.5, B0: 0.32, G: 1.0, Kp: 7.0, Ki: 6.5, Kd: 0.75, tau_p: 0.13, tau_v: 0.40, w_p: 0.70, w_v: 0.25}
      law: {"1": 2.2, "theta": 1.5, "omega": 0.35, "D": 0.5, "D*dD*theta": 1.3, "D*dD*omega": 0.1}

models:
  c1: {train: [{subject: C1, trial: 1}, {subject: C1, trial: 2}]}
  c2: {train: [{subject: C2, trial: 1}, {subject: C2, trial: 2}]}
  c3: {train: [{subject: C3, trial: 1}, {subject: C3, trial: 2}]}
