"""Result path templates (docs/results.md) and the figures' and tables' labels, written once."""


#: Result path templates (relative to the working directory).
PATHS = {
    "trial": "results/trials/{subject}/{task}/trial{nn}.parquet",
    "fetched": "results/raw/{subject}_{task}.fetched.json",
    "constants": "results/constant/{subject}.csv",
    "subject_nmm": "results/constant/{subject}_nmm.json",
    "controller_nmm": "results/constant/{subject}/controller_joint.json",
    "controller_rounds": "results/constant/{subject}/controller_joint.csv",
    "sweep": "results/sensitivity/{subject}_trial{nn}.csv",
    "profile": "results/profiles/{subject}/trial{nn}.{method}.parquet",
    "profile_row": "results/profiles/rows/{subject}_trial{nn}.{method}.json",
    "model": "results/models/{model}/{name}",
    "validation_rows": "results/validation/rows/{model}_{subject}.csv",
    "figure": "results/figures/{name}.png",
    "table": "results/tables/{name}",
    "position_profile": "results/profiles/{subject}/position/trial{nn}.{method}.parquet",
    "position_phase": "results/profiles/{subject}/position/trial{nn}.phase.csv",
    "position_profile_row": "results/profiles/rows/position/{subject}_trial{nn}.{method}.json",
    "position_validation": "results/validation/position/{model}.csv",
}
#: The figures of imposed-position trials (docs/methods/position.md): name -> (title, what it shows).
POSITION_FIGURES = {
    "position_stiffness_angle": ("Stiffness against the operating angle", "k(t) against theta_op, constant fits, laws"),
    "position_stiffness_torque": ("Stiffness against the background torque", "constant K against T0, per trial"),
    "position_torque": ("Torque: data and the impedance model", "one trial's torque, data vs model"),
    "position_profile": ("Optimized stiffness k(t) with its 95 % band", "k(t), band, operating angle"),
    "position_frf": ("Torque/angle frequency response and coherence", "Welch estimates vs the fitted K-B-I"),
}
#: The thesis's model roles and the numbers of their tables and figures (Tables/Figs 5.2-5.4).
ROLE_NUMBER = {"model1": 2, "model2": 3, "combined": 4}
#: The Chapter 5 figures: how each is drawn and labelled in the report.
LAW_FIGURES = {
    "fig5_2": {"title": "Model performance, predictive Model 1 (Table 5.2)", "columns": 1, "subject_nmm": False,
               "content": "Model 1 on its training trial"},
    "fig5_3": {"title": "Model performance, predictive Model 2 (Table 5.3)", "columns": 1, "subject_nmm": False,
               "content": "Model 2 on its training trial"},
    "fig5_4": {"title": "Model performance, combined predictive model (Table 5.4)", "columns": 1,
               "subject_nmm": False, "content": "Combined model on its training trials"},
    "fig5_5": {"title": "Step response with the combined predictive law (Section 5.3.3) and with constant stiffness",
               "columns": 2, "subject_nmm": True, "content": "step response, combined law vs constant"},
    "fig5_6": {"title": "Disturbance rejection of another subject under the combined predictive law", "columns": 1,
               "subject_nmm": False, "content": "other subject under the combined law"},
}


