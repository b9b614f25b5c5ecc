# A subject the project never saw, added by config (docs/data-formats.md, "Adding a subject"), and a model trained on
# three of its six disturbance trials:
#
#   snakemake --cores 2 --configfile config/config.yaml config/examples/new_subject.yaml
#
# N1 is synthetic: its hidden law below shares no term but the constant with S1's or
# S2's (config/config.yaml). Only the recovery report (results/models/new3/recovery.csv)
# reads it; the model is fitted on N1's trials 1-3 and scored on trials 4-6
# (results/models/new3/performance.csv).
subjects:
  N1:
    height_m: 1.72
    mass_kg: 68
    age: 35
    synthetic:
      trials: {step: 6, disturbance: 6}
      nmm: {K0: 1.3, B0: 0.28, G: 1.05}
      law: {"1": 1.6, "D*theta": 3.0, "dD": 0.3, "D*omega": 0.5}

models:
  new3:
    train: [{subject: N1, trial: 1}, {subject: N1, trial: 2}, {subject: N1, trial: 3}]
