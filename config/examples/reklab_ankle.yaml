# Real human data: five stationary ankle trials of one healthy subject, recorded in R. E. Kearney's lab
# (McGill University) and published in the NLID toolbox's repository reklab/reklab_public
# (stiffnessID/experimental_data.mat, GNU GPL v2; Jalaleddini, Sobhani Tehrani & Kearney, IEEE TBME 2017).
# The ankle is driven by a stiff position-controlled actuator with a small pseudo-random perturbation
# around a fixed angle while the subject holds a steady contraction: imposed-position trials (task
# position, docs/model.md "Imposed-position trials"). 60 s at 1 kHz each.
#
#   snakemake --cores 2 --configfile config/config.yaml config/examples/reklab_ankle.yaml
#
# adds the subject to the default (synthetic) cohort. Its raw_dir holds position/trial01.csv ... trial05.csv,
# the five trials in the raw format (docs/data-formats.md): time_s, theta_rad = the toolbox's channel pos1,
# torque_nm = -tq1 (tq1 is the joint's reaction torque; the raw format wants the torque the actuator applies).
# The trials in order: trial01 = z_pf, 02 = z_pf2 (plantarflexor contraction), 03 = z_df, 04 = z_df2,
# 05 = z_df3 (dorsiflexor contraction).
#
# With the original file from the source repository instead, no conversion is needed: name its objects and
# channels, and flip the torque's sign (config/examples/reklab_ankle_nldat.yaml does exactly this):
#
#   RK1:
#     joint: ankle
#     torque_sign: -1                           # tq1 is the reaction torque
#     raw_dir: /path/to/reklab_public/stiffnessID
#     channels: {theta_rad: pos1, torque_nm: tq1}
#     recordings:
#       position: {file: experimental_data.mat, objects: [z_pf, z_pf2, z_df, z_df2, z_df3]}

subjects:
  RK1:
    joint: ankle                                # no height or mass: only position trials (I is estimated)
    raw_dir: ../shared/realdata/reklab_ankle_stationary

models:
  reklab_ankle:                                 # one law of the five trials: does k follow the contraction?
    task: position
    train: [{subject: RK1, trial: 1}, {subject: RK1, trial: 2}, {subject: RK1, trial: 3},
            {subject: RK1, trial: 4}, {subject: RK1, trial: 5}]
