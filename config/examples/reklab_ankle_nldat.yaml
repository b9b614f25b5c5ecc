# The same five ankle trials as config/examples/reklab_ankle.yaml, read from the NLID toolbox's original
# file as published (MATLAB classdef nldat objects, read with the mat-io package): the channels named,
# the objects in trial order, the torque's sign flipped (tq1 is the joint's reaction torque).
#
#   snakemake --cores 2 --configfile config/config.yaml config/examples/reklab_ankle_nldat.yaml

subjects:
  RK1:
    joint: ankle
    torque_sign: -1
    raw_dir: ../shared/realdata/reklab_ankle_stationary/original
    channels: {theta_rad: pos1, torque_nm: tq1}
    recordings:
      position: {file: experimental_data.mat, objects: [z_pf, z_pf2, z_df, z_df2, z_df3]}
