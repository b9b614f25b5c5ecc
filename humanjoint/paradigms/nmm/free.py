"""Which NMM constants a subject's step trials can identify (thesis Section 2.6.1; docs/methods/chapter2-3.md).

:func:`choose_free` admits candidates one at a time by the correlation of
their estimates (:func:`humanjoint.paradigms.nmm.constants.identifiability`);
:func:`auto_free` keeps each admitted one only while the fit with it stays
``ok``. The constant fits themselves are :mod:`.constants`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from .constants import MAX_CORRELATION, _jacobian, fit_trials, identifiability, resolve_bounds

#: Candidates :func:`choose_free` tries for a subject's step trials, in order: the thesis's three,
#: then what a step response can show besides (docs/methods/chapter2-3.md): the integral gain, the
#: visual delay (the target is seen late), the channel weights' sum (the steady state is 1/W), the
#: proportional gain. Kd acts with B0 as a sum on step trials; G with Kp, Ki, Kd as a product.
STEP_CANDIDATES = ("K0", "B0", "G", "Ki", "tau_v", "w_p", "Kp", "Kd")

def choose_free(params: NMMParams, trials: Sequence[Trial], candidates: Sequence[str] = STEP_CANDIDATES, *,
                bounds: Mapping | None = None, law=None, max_correlation: float = MAX_CORRELATION,
                always: Sequence[str] = (), held=None) -> tuple[tuple[str, ...], list[dict]]:
    """The constants these trials can identify, decided by the correlation of their estimates.

    From the Jacobian of the residual in every candidate at ``params`` (one
    evaluation per candidate and side), the candidates are taken in order and
    each is kept when, with the ones kept before it, ``J'J`` stays regular
    and no two estimates are correlated beyond ``max_correlation``. Returns the
    chosen constants and one row per candidate: ``constant chosen
    max_correlation with`` (the kept constant it is most correlated with). ``held``: per trial a profile
    held in place of ``K0``/``B0`` (:func:`.constants.fit_trials`).
    """
    candidates = tuple(dict.fromkeys([*always, *candidates]))
    lo, hi = resolve_bounds(candidates, bounds)
    ranges = dict(zip(candidates, zip(lo, hi)))
    jac, _ = _jacobian(params, trials, candidates, law, ranges, held)
    chosen: list[int] = []
    rows = []
    for j, name in enumerate(candidates):
        trial_set = [*chosen, j]
        corr = identifiability(jac[:, trial_set])
        off = np.where(np.eye(len(trial_set), dtype=bool), 0.0, corr)
        worst = float(np.nanmax(off[-1])) if len(trial_set) > 1 else 0.0
        ok = bool(np.all(np.isfinite(corr))) and (worst <= max_correlation or name in always)
        partner = candidates[trial_set[int(np.nanargmax(off[-1]))]] if len(trial_set) > 1 and np.all(np.isfinite(corr)) else ""
        rows.append({"constant": name, "chosen": ok, "max_correlation": worst if np.all(np.isfinite(corr)) else 1.0,
                     "with": partner})
        if ok:
            chosen.append(j)
    return tuple(candidates[j] for j in chosen), rows



def auto_free(params: NMMParams, trials: Sequence[Trial], candidates: Sequence[str] = STEP_CANDIDATES, *,
              bounds: Mapping | None = None, law=None, log=None, held=None) -> tuple[str, ...]:
    """The constants to free on ``trials``: the candidates :func:`choose_free` admits, each then kept only while
    the fit with it stays ``ok`` (identified and off its bounds), in order; the first candidate always.
    ``held``: per trial a profile held in place of ``K0``/``B0`` (:func:`.constants.fit_trials`)."""
    admitted, rows = choose_free(params, trials, candidates, bounds=bounds, law=law, held=held)
    chosen: list[str] = []
    for name in admitted:
        trial = fit_trials(params, trials, free=(*chosen, name), bounds=bounds, law=law, held=held)
        if trial.status == st.OK or not chosen:
            chosen.append(name)
        if log is not None:
            log.info("identifiability: %s %s (%s)", name, "freed" if name in chosen else "held", trial.status)
    if log is not None:
        log.info("correlation check of the candidates: %s", rows)
    return tuple(chosen)
