"""The neuro-motor model (NMM) of the elbow: constants, simulator, stiffness laws (docs/model.md).

Names load lazily: ``NMMParams`` and the law module do not pull in numba.
"""

from ..lazy import lazy_getattr

_LAZY = {
    "NMMParams": ".params",
    "ANALYSIS_DT": ".params",
    "SIMULATION_DT": ".params",
    "K_MIN": ".params",
    "K_MAX": ".params",
    "SIGNALS": ".law",
    "LawError": ".law",
    "StiffnessLaw": ".law",
    "canonical": ".law",
    "parse_term": ".law",
    "term_name": ".law",
    "term_unit": ".law",
    "SimResult": ".simulator",
    "SimulationError": ".simulator",
    "simulate": ".simulator",
}

__all__ = list(_LAZY)


__getattr__ = lazy_getattr(__name__, _LAZY)
