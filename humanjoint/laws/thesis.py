"""The thesis's published predictive stiffness models (Chapter 5), written once.

Coefficients and units as printed in thesis Table 5.5 (= Tables 5.2-5.4);
a 0 there means the term is not in that model. docs/model.md ("Units"): the size
of the alpha^3 coefficient only makes sense with angles in degrees, so the
pipeline reads these tables as **degree-based** (theta, omega, alpha in deg,
deg/s, deg/s^2) and converts them to SI with
:meth:`humanjoint.nmm.StiffnessLaw.from_degree_regressors`.
"""

from __future__ import annotations

from ..nmm import StiffnessLaw

#: Thesis Table 5.5: term -> (unit as printed, {model: coefficient}).
TABLE_5_5: dict[str, tuple[str, dict[str, float]]] = {
    "1": ("N m/rad", {"model1": -0.2714, "model2": -0.222, "combined": -0.251}),
    "theta": ("N m/rad^2", {"model1": -0.0983, "model2": -0.106, "combined": -0.171}),
    "omega": ("N m s/rad^2", {"model1": -0.0198, "model2": -0.0091, "combined": -0.0035}),
    "alpha^3": ("N m s^6/rad^4", {"model1": -6.38e-10, "model2": -5.18e-10, "combined": 0.0}),
    "D": ("rad^-1", {"model1": 0.0, "model2": 0.464, "combined": 0.149}),
    "D*dD*theta": ("s/(N m rad^2)", {"model1": 0.0029, "model2": -0.0022, "combined": -0.0072}),
    "D*dD*omega": ("s^2/(N m rad^2)", {"model1": 0.0035, "model2": -0.00065, "combined": -0.0019}),
    "D*dD^2": ("s^2/(N^2 m^2 rad)", {"model1": -0.0024, "model2": 0.0018, "combined": 0.0}),
}

#: The thesis's models (Table 5.1): subject and disturbance trials they were fitted on.
TABLE_5_1: dict[str, dict] = {
    "model1": {"label": "Model 1", "subject": 2, "trials": [1]},
    "model2": {"label": "Model 2", "subject": 2, "trials": [2]},
    "combined": {"label": "Combined Model", "subject": 2, "trials": [1, 2]},
}

#: Improvement over the trial's optimized constant stiffness on the training
#: trials (Sections 5.3.1-5.3.3): Model 1 46 %, Model 2 62 %, Combined 27 % (trial 1) and 47 % (trial 2).
IMPROVEMENT: dict[str, dict[int, float]] = {
    "model1": {1: 0.46},
    "model2": {2: 0.62},
    "combined": {1: 0.27, 2: 0.47},
}

#: The thesis's tables of a role's coefficients (Tables 5.2-5.4) and figures (5.2-5.4).
ROLE_TABLE = {"model1": "5.2", "model2": "5.3", "combined": "5.4"}
ROLES = tuple(TABLE_5_1)


def thesis_law(role: str, *, si: bool = True) -> StiffnessLaw:
    """A thesis model as a law: degree-based as printed (``si=False``) or converted to SI."""
    if role not in ROLES:
        raise ValueError(f"unknown thesis model {role!r}; choose from {', '.join(ROLES)}")
    mapping = {term: models[role] for term, (_, models) in TABLE_5_5.items() if models[role] != 0.0}
    law = StiffnessLaw.from_dict(mapping, source=f"thesis Table 5.5, {TABLE_5_1[role]['label']}")
    return law.from_degree_regressors() if si else law
