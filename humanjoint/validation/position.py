"""Position laws on trials they were not fitted on (docs/methods/position.md, "Validation").

Two strategies, each scored by the torque of the held-out trial
(:func:`humanjoint.laws.position.score_law`: VAF and ``1 - SSE_law / SSE_const``):

* ``as_is`` -- the model's law, B and I as fitted, on every position trial of
  every subject (training trials flagged);
* ``leave_one_out`` -- for each training trial of a model with at least two:
  the same terms refitted on the other training trials (coefficients, B, I,
  an offset per trial: :func:`humanjoint.laws.position.refit_terms`), scored on the one left out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import pandas as pd

from ..laws.position import PositionLaw, PositionTraining, refit_terms, score_law

#: Columns of ``results/validation/position/{model}.csv``.
POSITION_VALIDATION_COLUMNS = ("model", "subject", "trial", "strategy", "train", "improvement", "vaf_law", "vaf_const",
                               "sse_law", "sse_const", "status", "terms")
STRATEGIES = ("as_is", "leave_one_out")


def validate_position_model(model: str, law: PositionLaw, B: float, inertia: float,
                            items: Mapping[tuple, PositionTraining], train: Sequence[tuple],
                            profiles: Mapping | None = None, settings: Mapping | None = None) -> pd.DataFrame:
    """Rows of :data:`POSITION_VALIDATION_COLUMNS` for one model.

    ``items``: (subject, trial) -> the trial with its T0 (and held reflex
    torque); ``train``: the model's training keys.
    """
    bounds = (law.k_min, law.k_max)
    rows = []
    for key, item in sorted(items.items()):
        score = score_law(law, B, inertia, item)
        rows.append({"model": model, "subject": key[0], "trial": key[1], "strategy": "as_is", "train": key in train,
                     **{k: score[k] for k in ("improvement", "vaf_law", "vaf_const", "sse_law", "sse_const", "status")},
                     "terms": " ".join(law.terms)})
    present = [key for key in train if key in items]
    if len(present) >= 2:
        for held in present:
            others = [items[key] for key in present if key != held]
            refit = refit_terms(law.terms, others, bounds)
            score = score_law(refit.law, refit.B, refit.inertia, items[held])
            rows.append({"model": model, "subject": held[0], "trial": held[1], "strategy": "leave_one_out",
                         "train": False, **{k: score[k] for k in ("improvement", "vaf_law", "vaf_const", "sse_law",
                                                                  "sse_const", "status")},
                         "terms": " ".join(refit.law.terms)})
    return pd.DataFrame(rows, columns=list(POSITION_VALIDATION_COLUMNS))
