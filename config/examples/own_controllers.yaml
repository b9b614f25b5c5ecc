# Three synthetic subjects, each with its own controller (delays, channel weights and PID gains 15-50 %
# off the model's defaults, docs/model.md) and a hidden law of a term structure no stage was tuned on.
# Their controllers are identified together with their profiles (profiles.controller: joint,
# docs/methods/controller.md); to compare, run once more with --config profiles='{controller: step}'
# in another working directory. Only the example's targets, e.g.:
#
#   snakemake --cores 2 --configfile config/config.yaml config/examples/own_controllers.yaml \
#       results/models/d1/coefficients.csv results/models/d2/coefficients.csv results/models/d3/coefficients.csv
#
# Each has 4 disturbance trials (the controller refit trains on 1 and 3 and is judged on 2 and 4) and
# 4 step trials; models d1-d3 are trained on trials 1 and 2, so trials 3 and 4 are held out from the law.
profiles:
  methods: [full]         # the profile the law screen reads (laws.screen.profile_method); interval is not needed here
  controller: joint       # these subjects' controllers identified with their profiles (docs/methods/controller.md)
subjects:
  D1:
    height_m: 1.72
    mass_kg: 70
    synthetic:
      trials: {step: 4, disturbance: 4}
      nmm: {K0: 1.3, B0: 0.28, G: 1.0, Kp: 8.5, Ki: 5.5, Kd: 0.85, tau_p: 0.11, tau_v: 0.44, w_p: 0.62, w_v: 0.32}
      law: {"1": 1.8, "theta": 2.0, "D*omega": 0.5, "omega^2": 0.3}
  D2:
    height_m: 1.60
    mass_kg: 58
    synthetic:
      trials: {step: 4, disturbance: 4}
      nmm: {K0: 1.0, B0: 0.20, G: 1.0, Kp: 4.2, Ki: 11.0, Kd: 0.40, tau_p: 0.20, tau_v: 0.27, w_p: 0.92, w_v: 0.14}
      law: {"1": 1.3, "D": 0.6, "theta^2": 3.0, "dD*theta": 0.4}
  D3:
    height_m: 1.88
    mass_kg: 95
    synthetic:
      trials: {step: 4, disturbance: 4}
      nmm: {K0: 1.7, B0: 0.36, G: 1.0, Kp: 8.8, Ki: 10.5, Kd: 0.95, tau_p: 0.18, tau_v: 0.48, w_p: 0.66, w_v: 0.29}
      law: {"1": 2.4, "D*theta": 1.8, "omega": 0.3, "D^2": 0.8}

models:
  d1: {train: [{subject: D1, trial: 1}, {subject: D1, trial: 2}]}
  d2: {train: [{subject: D2, trial: 1}, {subject: D2, trial: 2}]}
  d3: {train: [{subject: D3, trial: 1}, {subject: D3, trial: 2}]}
