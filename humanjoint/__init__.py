"""humanjoint: a predictive stiffness model of the human elbow, from recordings to law.

Reproduces the method of Chapters 2-6 of the thesis (docs/index.md). The public
names below load lazily, so that a rule script importing only
``humanjoint.io`` does not pay for the compiled simulator.
"""

from .lazy import lazy_getattr

__version__ = "0.1.0"

_LAZY = {
    "NMMParams": "humanjoint.nmm",
    "SimResult": "humanjoint.nmm",
    "StiffnessLaw": "humanjoint.nmm",
    "simulate": "humanjoint.nmm",
}

__all__ = [*_LAZY, "__version__"]


__getattr__ = lazy_getattr(__name__, _LAZY)
