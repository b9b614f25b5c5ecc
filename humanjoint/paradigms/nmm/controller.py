"""A subject's controller constants identified together with its k(t) profiles (docs/methods/controller.md).

The step trials fix the constants they can see (:mod:`.free`); a subject
whose delays, channel weights or PID gains differ from the defaults in ways a
step response does not show keeps wrong ones, and the disturbance trials'
profiles then absorb the error (thesis Section 4.3: k(t) is fitted with the
controller held). :func:`identify_controller` alternates:

1. the profile of every training disturbance trial with the current constants;
2. the constants the identifiability check admits (:func:`.free.auto_free`,
   candidates :data:`DISTURBANCE_CANDIDATES`), fitted with each training
   trial's k(t) and B held at its profile (``fit_trials(..., held=...)``),
   on those trials and, with ``use_steps``, the step trials (K0 held); and
   the same refit with each training trial's constant stiffness (K0 fitted
   per trial with the current constants) held instead;
3. the held-out score of each refit on the disturbance trials not used in
   1-2 (:func:`held_out_sse`); the better of the two goes on.

Round ``r`` is kept while its held-out SSE is lower than the best so far by
more than ``min_gain`` of it; the first round that does not improve, a failed
refit, or ``max_iter`` rounds stop the scheme, and the constants of the best
round (round 0: the step-fitted ones) are the result, so the scheme never
hands on constants that predict the held-out trials worse than the step fit.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from .constants import fit_constant, fit_trials
from .free import auto_free

log = logging.getLogger(__name__)

#: What a disturbance trial with k(t) and B held can show of the controller, in the order the identifiability
#: check admits them: the proprioceptive path first (it answers the disturbance), then the PID gains, the
#: visual path, the loop gain last (G scales Kp, Ki, Kd together, so it is admitted only when they are not).
DISTURBANCE_CANDIDATES = ("tau_p", "w_p", "Kp", "Kd", "Ki", "tau_v", "w_v", "G")
#: Controller constants a round reports (before/after), whether freed or not.
REPORTED = ("G", "Kp", "Ki", "Kd", "tau_p", "tau_v", "w_p", "w_v")
#: Columns of ``results/constant/{subject}/controller_joint.csv``, one row per round (round 0: step constants).
JOINT_COLUMNS = ("subject", "round", "hold", "free", "status", "profile_sse", "train_sse", "heldout_sse", "heldout_gain", "kept",
                 *REPORTED, "train_trials", "heldout_trials", "message")


@dataclass(frozen=True)
class JointSettings:
    """Settings of :func:`identify_controller` (``profiles.controller_joint`` in the config).

    max_iter : rounds of profile and constants at most.
    min_gain : a round is kept when it lowers the held-out SSE by more than this fraction of the best so far.
    use_steps : also fit the step trials (K0 held) when refitting the constants.
    candidates : constants the identifiability check may admit.
    delay_rounds : alternations of the gradient fit and the delay search in a refit at most (a delay and the
        gain it trades against creep toward each other, so more than a step fit needs; each costs ~0.1 s).
    """

    max_iter: int = 3
    min_gain: float = 0.01
    use_steps: bool = True
    candidates: tuple[str, ...] = DISTURBANCE_CANDIDATES
    delay_rounds: int = 20

    @classmethod
    def from_config(cls, settings: Mapping | None) -> JointSettings:
        settings = dict(settings or {})
        unknown = sorted(set(settings) - {"max_iter", "min_gain", "use_steps", "candidates", "delay_rounds"})
        if unknown:
            raise ValueError(f"profiles.controller_joint: unknown settings {unknown}; "
                             "known: max_iter, min_gain, use_steps, candidates, delay_rounds")
        out = cls(**{**settings, **({"candidates": tuple(settings["candidates"])} if "candidates" in settings else {})})
        if out.max_iter < 1:
            raise ValueError(f"profiles.controller_joint.max_iter: {out.max_iter}; give at least 1 round")
        if not 0.0 <= out.min_gain < 1.0:
            raise ValueError(f"profiles.controller_joint.min_gain: {out.min_gain}; give a fraction in [0, 1)")
        return out


@dataclass
class JointResult:
    """The outcome: the best round's constants, every round's row (:data:`JOINT_COLUMNS`)."""

    params: NMMParams
    rounds: list[dict] = field(default_factory=list)
    best_round: int = 0
    message: str = ""


def split_trials(trials: Sequence[Trial]) -> tuple[list[Trial], list[Trial]]:
    """Training and held-out disturbance trials: every other trial by number, the first trained on.

    Alternating keeps both halves spread over the session (fatigue, learning) rather than early vs late.
    """
    ordered = sorted(trials, key=lambda t: t.number)
    return ordered[0::2], ordered[1::2]


def held_out_sse(params: NMMParams, trials: Sequence[Trial], bounds: Mapping | None = None) -> float:
    """Sum over ``trials`` of each trial's constant-stiffness SSE [rad^2] with ``params`` (K0 fitted per trial,
    thesis Section 5.4's yardstick); ``inf`` when a fit fails (the constants do not predict that trial).

    A single K per held-out trial cannot absorb a wrong controller as a free k(t) does, so this
    ranks controller constants by how they predict trials they were not fitted on.
    """
    total = 0.0
    for trial in trials:
        fit = fit_constant(params, trial, free=("K0",), bounds=bounds)
        if fit.status not in (st.OK, st.AT_BOUND):
            return float("inf")
        total += fit.sse if fit.ok else _sse_at(fit.params, trial)  # at a bound: the SSE there
    return total


def _sse_at(params: NMMParams, trial: Trial) -> float:
    from .simulate import simulate_trial

    result = simulate_trial(params, trial)
    return result.sse(trial.theta) if result.ok else float("inf")


def _row(subject, r, params, free, status, train_sse, heldout, gain, kept, train, test, message,
         profile_sse=np.nan, hold="") -> dict:
    return {"subject": subject, "round": r, "hold": hold, "free": " ".join(free), "status": status,
            "profile_sse": profile_sse,
            "train_sse": train_sse,
            "heldout_sse": heldout, "heldout_gain": gain, "kept": kept,
            **{k: float(getattr(params, k)) for k in REPORTED},
            "train_trials": " ".join(str(t.number) for t in train),
            "heldout_trials": " ".join(str(t.number) for t in test), "message": message}


def identify_controller(params: NMMParams, disturbance: Sequence[Trial], steps: Sequence[Trial],
                        fit_profile: Callable[[NMMParams, Trial], object], *, settings: JointSettings | None = None,
                        bounds: Mapping | None = None, logger: logging.Logger | None = None) -> JointResult:
    """The alternating identification of the module docstring.

    Parameters
    ----------
    params : NMMParams
        The step-fitted constants (round 0).
    disturbance, steps : sequences of Trial
        The subject's disturbance trials (split by :func:`split_trials`) and step trials.
    fit_profile : callable
        ``fit_profile(params, trial)`` -> a :class:`humanjoint.profiles.base.ProfileResult` (the profile stage's
        method and regularization); its ``k`` and ``B_steps`` are held in the refit.
    settings : JointSettings
    bounds : mapping, optional
        Search ranges of the constants (:data:`.constants.DEFAULT_BOUNDS` otherwise).

    Returns
    -------
    JointResult
        With fewer than two disturbance trials nothing is held out: the step constants, said so.
    """
    settings = settings or JointSettings()
    logger = logger or log
    subject = disturbance[0].subject if disturbance else ""
    train, test = split_trials(disturbance)
    if not test:
        msg = "fewer than two disturbance trials: no held-out trial to judge a refit by; step constants kept"
        return JointResult(params, [_row(subject, 0, params, (), st.OK, np.nan, np.nan, 0.0, True, train, test, msg)],
                           0, msg)
    best, best_sse = params, held_out_sse(params, test, bounds)
    rounds = [_row(subject, 0, params, (), st.OK, np.nan, best_sse, 0.0, True, train, test, "step-fitted constants")]
    best_round, current, message = 0, params, ""
    for r in range(1, settings.max_iter + 1):
        profiles = [fit_profile(current, trial) for trial in train]
        bad = [t.number for t, p in zip(train, profiles) if p.status == st.FAILED or not np.isfinite(p.sse)]
        if bad:
            message = f"round {r}: the profiles of trials {bad} failed; stopped"
            rounds.append(_row(subject, r, current, (), st.FAILED, np.nan, np.nan, np.nan, False, train, test, message))
            break
        held = [{"stiffness": p.k, "damping": p.B_steps} for p in profiles]
        # the same refit with each trial's constant stiffness held instead: the held-out score's own model,
        # which a profile bent by a wrong controller cannot mislead; the candidate that predicts better is taken
        constant = [fit_constant(current, trial, free=("K0",), bounds=bounds) for trial in train]
        candidates = {"profile": held,
                      "constant": [{"stiffness": c.params.K0, "damping": current.B0} for c in constant]}
        tried = {}
        for hold, held_k in candidates.items():
            fit_set, fit_held = list(train), list(held_k)
            if settings.use_steps:
                fit_set += list(steps)
                fit_held += [None] * len(steps)
            free = auto_free(current, fit_set, settings.candidates, bounds=bounds, held=fit_held)
            fit = fit_trials(current, fit_set, free=free, bounds=bounds, held=fit_held,
                             delay_rounds=settings.delay_rounds)
            sse = held_out_sse(fit.params, test, bounds) if fit.status in (st.OK, st.AT_BOUND) else float("inf")
            logger.info("%s round %d, %s held: freed %s, %s, held-out SSE %.4g", subject, r, hold, ",".join(free),
                        fit.status, sse)
            tried[hold] = (sse, free, fit)
        hold = min(tried, key=lambda h: tried[h][0])
        sse, free, fit = tried[hold]
        if not np.isfinite(sse):
            message = (f"round {r}: no refit predicts the held-out trials "
                       f"({'; '.join(f'{h}: {f.status} {f.message}' for h, (_, _, f) in tried.items())}); stopped")
            rounds.append(_row(subject, r, fit.params, free, fit.status, np.nan, np.nan, np.nan, False, train, test,
                               message, hold=hold))
            break
        gain = 1.0 - sse / best_sse if np.isfinite(best_sse) and best_sse > 0 else (0.0 if not np.isfinite(sse) else 1.0)
        kept = bool(np.isfinite(sse) and gain > settings.min_gain)
        logger.info("%s round %d (%s held): freed %s, train SSE %.4g, held-out SSE %.4g (gain %.3g over round %d): %s",
                    subject, r, hold, ",".join(free), fit.sse, sse, gain, best_round, "kept" if kept else "not kept")
        rounds.append(_row(subject, r, fit.params, free, fit.status, fit.sse, sse, gain, kept, train, test,
                           fit.message, profile_sse=sum(float(p.sse) for p in profiles), hold=hold))
        if not kept:
            message = f"round {r} did not lower the held-out SSE by more than {settings.min_gain:g}; stopped"
            break
        best, best_sse, best_round, current = fit.params, sse, r, fit.params
    else:
        message = f"stopped after max_iter = {settings.max_iter} rounds"
    for row in rounds:
        row["kept"] = row["round"] == best_round
    return JointResult(best, rounds, best_round, message)
