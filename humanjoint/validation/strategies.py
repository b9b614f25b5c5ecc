"""How a law is scored on a trial it was not fitted on, declared once in :data:`STRATEGIES` (thesis 5.4, 7.1).

Each strategy takes a :class:`humanjoint.validation.cross.Fold` (the law, the
subject's constants, the held-out trial, the fold's other trials) and returns
the held-out trial's SSE and status; :func:`humanjoint.validation.cross.validate_model`
runs the ones ``validation.strategies`` names. Entries load lazily.
"""

from __future__ import annotations

from ..registry import Registry

#: name -> strategy ``(Fold) -> (SSE on the held-out trial, status)``; config ``validation.strategies``.
STRATEGIES = Registry("validation strategy")
STRATEGIES.register("as_is", "humanjoint.validation.cross:as_is", default=True, description="the law as fitted, the subject's constants")
STRATEGIES.register("refit_constants", "humanjoint.validation.cross:with_refit_constants", default=True,
                    description="the law kept, the subject's constants re-fitted with it on the fold")
STRATEGIES.register("refit_law", "humanjoint.validation.cross:with_refit_law", default=True,
                    description="the law's terms kept, its coefficients re-fitted in closed loop on the fold")
STRATEGIES.register("refit_subject", "humanjoint.validation.cross:with_refit_subject", default=True,
                    description="the law's coefficients and the subject's identifiable controller constants "
                                "re-fitted together on the fold and the subject's step trials")
STRATEGIES.register("constants_only", "humanjoint.validation.cross:constants_only", default=True,
                    description="control: constant stiffness, K0 and the same constants re-fitted on the fold")
