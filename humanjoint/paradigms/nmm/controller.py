"""A subject's controller constants identified together with its k(t) profiles (docs/methods/controller.md).

The step trials fix the constants they can see (:mod:`.free`); a subject
whose delays, channel weights or PID gains differ from the defaults in ways a
step response does not show keeps wrong ones, and the disturbance trials'
profiles then absorb the error (thesis Section 4.3: k(t) is fitted with the
controller held). :func:`identify_controller` alternates:

1. the profile of every training disturbance trial with the current constants; one that fails is fitted
   once more with the other profile method (``failed_profile: retry``) and, failing again (or with
   ``failed_profile: drop``), left out of this round's profile-held refit; the row says which;
2. the constants the identifiability check admits (:func:`.free.auto_free`,
   candidates :data:`DISTURBANCE_CANDIDATES`), fitted with each training
   trial's k(t) and B held at its profile (``fit_trials(..., held=...)``),
   on those trials and, with ``use_steps``, the training step trials (K0 held); and
   the same refit with each training trial's constant stiffness (K0 fitted
   per trial with the current constants) held instead;
3. the held-out score of each refit on the disturbance trials not used in
   1-2 (:func:`held_out_sse`), and with ``step_guard`` the step guard on the step trials
   (:func:`step_guard_passes`): of the refits that pass the guard, the one that predicts better goes on.

Round ``r`` is kept while its held-out SSE is lower than the best so far by
more than ``min_gain`` of it and it passes the step guard; the first round that does not, a failed
refit, fewer than half the training trials with a profile, or ``max_iter`` rounds stop the scheme, and the
constants of the best round (round 0: the step-fitted ones) are the result, so the scheme never
hands on constants that predict the held-out trials worse than the step fit.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields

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
#: What a training trial whose profile failed in a round gets (:class:`JointSettings`).
FAILED_PROFILE = ("retry", "drop")
#: How a candidate controller is fitted and judged (:class:`JointSettings` ``criterion``): ``heldout_sse``, the
#: rounds of :func:`identify_controller`; ``likelihood``, :func:`identify_by_likelihood`.
CRITERIA = ("heldout_sse", "likelihood")
#: What the likelihood scheme moves: the loop's gains as the loop sees them (G folded in, G set to 1), both
#: delays and both channel weights. B0 and K0 are not among them: every profile fits its own k(t) and B.
LIKELIHOOD_FREE = ("Kp", "Ki", "Kd", "tau_p", "tau_v", "w_p", "w_v")
#: Nelder-Mead's first simplex: one step of this size from the start in each coordinate (log gains, delays [s],
#: weights), about a fifth of the spread of the subjects' own constants around the defaults.
LIKELIHOOD_STEP = {"Kp": 0.3, "Ki": 0.3, "Kd": 0.3, "tau_p": 0.03, "tau_v": 0.05, "w_p": 0.1, "w_v": 0.07}
#: Controller constants a round reports (before/after), whether freed or not.
REPORTED = ("G", "Kp", "Ki", "Kd", "tau_p", "tau_v", "w_p", "w_v")
#: Columns of ``results/constant/{subject}/controller_joint.csv``, one row per round (round 0: step constants).
JOINT_COLUMNS = ("subject", "round", "hold", "free", "status", "profile_sse", "train_sse", "heldout_sse", "heldout_gain",
                 "step_sse", "kept", *REPORTED, "train_trials", "heldout_trials", "step_trials",
                 "retried", "left_out", "message")


@dataclass(frozen=True)
class JointSettings:
    """Settings of :func:`identify_controller` (``profiles.controller_joint`` in the config).

    max_iter : rounds of profile and constants at most.
    min_gain : a round is kept when it lowers the held-out SSE by more than this fraction of the best so far.
    use_steps : also fit the step trials (K0 held) when refitting the constants.
    candidates : constants the identifiability check may admit.
    delay_rounds : alternations of the gradient fit and the delay search in a refit at most (a delay and the
        gain it trades against creep toward each other, so more than a step fit needs; each costs ~0.1 s).
    failed_profile : what a training trial whose profile fails in a round gets: ``retry`` (fitted once more with
        the other profile method, left out of the profile-held refit if that fails too) or ``drop`` (left out).
    step_guard : a refit is eligible only when it passes :func:`step_guard_passes` on the step trials.
    step_split : with the guard, hold every other step trial out of the refit (true) or keep every step trial in
        the refit and judge the guard on all of them (false: the refit may not fit the steps worse than the step fit).
    step_tolerance : the fraction of round 0's step SSE (the guard's step trials) a refit may add to it [-].
    criterion : ``heldout_sse`` (the rounds of :func:`identify_controller`) or ``likelihood``
        (:func:`identify_by_likelihood`).
    max_evals : the likelihood scheme's evaluations of the training trials' profiles at most.
    likelihood_steps : the likelihood scheme adds the step trials' likelihood (:func:`step_criterion`).
    """

    max_iter: int = 3
    min_gain: float = 0.01
    use_steps: bool = True
    candidates: tuple[str, ...] = DISTURBANCE_CANDIDATES
    delay_rounds: int = 20
    failed_profile: str = "retry"
    step_guard: bool = True
    step_split: bool = False
    step_tolerance: float = 0.0
    criterion: str = "heldout_sse"
    max_evals: int = 160
    likelihood_steps: bool = True

    @classmethod
    def from_config(cls, settings: Mapping | None) -> JointSettings:
        settings = dict(settings or {})
        known = [f.name for f in fields(cls)]
        unknown = sorted(set(settings) - set(known))
        if unknown:
            raise ValueError(f"profiles.controller_joint: unknown settings {unknown}; known: {', '.join(known)}")
        out = cls(**{**settings, **({"candidates": tuple(settings["candidates"])} if "candidates" in settings else {})})
        if out.max_iter < 1:
            raise ValueError(f"profiles.controller_joint.max_iter: {out.max_iter}; give at least 1 round")
        if not 0.0 <= out.min_gain < 1.0:
            raise ValueError(f"profiles.controller_joint.min_gain: {out.min_gain}; give a fraction in [0, 1)")
        if out.failed_profile not in FAILED_PROFILE:
            raise ValueError(f"profiles.controller_joint.failed_profile: {out.failed_profile!r}; "
                             f"give one of {', '.join(FAILED_PROFILE)}")
        if out.criterion not in CRITERIA:
            raise ValueError(f"profiles.controller_joint.criterion: {out.criterion!r}; give one of {', '.join(CRITERIA)}")
        if out.max_evals < 10:
            raise ValueError(f"profiles.controller_joint.max_evals: {out.max_evals}; give at least 10")
        if not out.step_tolerance >= 0.0:
            raise ValueError(f"profiles.controller_joint.step_tolerance: {out.step_tolerance}; give a fraction >= 0")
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


def _row(subject, r, params, free, status, train_sse, heldout, gain, kept, *, train, test, step_test, message,
         profile_sse=np.nan, hold="", step_sse=np.nan, retried=(), left_out=()) -> dict:
    def numbers(trials):
        return " ".join(str(t.number) for t in trials)

    return {"subject": subject, "round": r, "hold": hold, "free": " ".join(free), "status": status,
            "profile_sse": profile_sse, "train_sse": train_sse, "heldout_sse": heldout, "heldout_gain": gain,
            "step_sse": step_sse, "kept": kept, **{k: float(getattr(params, k)) for k in REPORTED},
            "train_trials": numbers(train), "heldout_trials": numbers(test), "step_trials": numbers(step_test),
            "retried": " ".join(map(str, retried)), "left_out": " ".join(map(str, left_out)), "message": message}


def step_sses(params: NMMParams, trials: Sequence[Trial]) -> list[float]:
    """Each step trial's SSE [rad^2] simulated with ``params`` as they are (K0 the subject's, as the step fit
    holds it; thesis Section 2.6.1); ``inf`` for a trial whose simulation diverges."""
    return [_sse_at(params, trial) for trial in trials]


def step_guard_passes(before: Sequence[float], after: Sequence[float], tolerance: float) -> bool:
    """The step guard: the guard's step trials' summed SSE ``after`` a refit may exceed round 0's (``before``)
    by at most ``tolerance`` of it. No step trial to judge by, or round 0 itself not finite: nothing to guard by."""
    base, new = float(np.sum(before)), float(np.sum(after))
    if not before or not np.isfinite(base):
        return True
    return bool(np.isfinite(new) and new <= (1.0 + tolerance) * base)


def _failed(profile) -> bool:
    return profile is None or profile.status == st.FAILED or not np.isfinite(profile.sse)


def _round_profiles(current, train, fit_profile, retry_profile, settings, logger, subject, r):
    """The round's profiles of the training trials: a failed one retried with ``retry_profile`` (``failed_profile:
    retry``) and, failing again, left out (``None``). Returns the profiles and the numbers retried / left out."""
    profiles, retried, left_out = [], [], []
    for trial in train:
        profile = fit_profile(current, trial)
        if _failed(profile) and settings.failed_profile == "retry" and retry_profile is not None:
            logger.warning("%s round %d: the profile of trial %d %s; retried with the other method", subject, r,
                           trial.number, getattr(profile, "status", "failed"))
            retried.append(trial.number)
            profile = retry_profile(current, trial)
        if _failed(profile):
            logger.warning("%s round %d: the profile of trial %d %s; left out of the profile-held refit", subject, r,
                           trial.number, getattr(profile, "status", "failed"))
            left_out.append(trial.number)
            profile = None
        profiles.append(profile)
    return profiles, retried, left_out


def identify_controller(params: NMMParams, disturbance: Sequence[Trial], steps: Sequence[Trial],
                        fit_profile: Callable[[NMMParams, Trial], object], *, settings: JointSettings | None = None,
                        bounds: Mapping | None = None, logger: logging.Logger | None = None,
                        retry_profile: Callable[[NMMParams, Trial], object] | None = None) -> JointResult:
    """The alternating identification of the module docstring.

    Parameters
    ----------
    params : NMMParams
        The step-fitted constants (round 0).
    disturbance, steps : sequences of Trial
        The subject's disturbance trials (split by :func:`split_trials`) and step trials (with ``step_guard``
        all refitted and judged by the guard, or with ``step_split`` split the same way: the first, third, ...
        refitted, the others judged).
    fit_profile : callable
        ``fit_profile(params, trial)`` -> a :class:`humanjoint.profiles.base.ProfileResult` (the profile stage's
        method and regularization); its ``k`` and ``B_steps`` are held in the refit.
    settings : JointSettings
    bounds : mapping, optional
        Search ranges of the constants (:data:`.constants.DEFAULT_BOUNDS` otherwise).
    retry_profile : callable, optional
        Like ``fit_profile`` with the other profile method: a training trial whose profile failed is fitted
        once more with it (``failed_profile: retry``).

    Returns
    -------
    JointResult
        With fewer than two disturbance trials nothing is held out: the step constants, said so.
    """
    settings = settings or JointSettings()
    logger = logger or log
    subject = disturbance[0].subject if disturbance else ""
    train, test = split_trials(disturbance)
    if settings.step_guard and settings.step_split and len(steps) >= 2:
        step_train, step_test = split_trials(steps)
    elif settings.step_guard:
        step_train, step_test = list(steps), list(steps)  # judged on the steps the refit saw
    else:
        step_train, step_test = list(steps), []
    rowargs = {"train": train, "test": test, "step_test": step_test}
    if not test:
        msg = "fewer than two disturbance trials: no held-out trial to judge a refit by; step constants kept"
        return JointResult(params, [_row(subject, 0, params, (), st.OK, np.nan, np.nan, 0.0, True, message=msg,
                                         **rowargs)], 0, msg)
    best, best_sse = params, held_out_sse(params, test, bounds)
    step0 = step_sses(params, step_test)
    note = "step-fitted constants"
    if settings.step_guard and not step_test:
        note += "; too few step trials: no step guard"
        logger.warning("%s: too few step trials to hold out, the refits are judged without the step guard", subject)
    rounds = [_row(subject, 0, params, (), st.OK, np.nan, best_sse, 0.0, True, step_sse=float(np.sum(step0)),
                   message=note, **rowargs)]
    best_round, current, message = 0, params, ""
    for r in range(1, settings.max_iter + 1):
        profiles, retried, left_out = _round_profiles(current, train, fit_profile, retry_profile, settings, logger,
                                                      subject, r)
        have = [(t, p) for t, p in zip(train, profiles) if p is not None]
        trials_note = {"retried": retried, "left_out": left_out}
        if len(have) < max(1, math.ceil(len(train) / 2)):
            message = (f"round {r}: the profiles of trials {left_out} failed (retried: {retried or 'none'}), "
                       f"fewer than half of the {len(train)} training trials left; stopped")
            rounds.append(_row(subject, r, current, (), st.FAILED, np.nan, np.nan, np.nan, False, message=message,
                               **rowargs, **trials_note))
            break
        # the same refit with each trial's constant stiffness held instead: the held-out score's own model,
        # which a profile bent by a wrong controller cannot mislead; the candidate that predicts better is taken.
        # It needs no profile, so a trial left out above still counts there.
        constant = [fit_constant(current, trial, free=("K0",), bounds=bounds) for trial in train]
        candidates = {"profile": ([t for t, _ in have], [{"stiffness": p.k, "damping": p.B_steps} for _, p in have]),
                      "constant": (list(train), [{"stiffness": c.params.K0, "damping": current.B0} for c in constant])}
        tried = {}
        for hold, (fit_set, fit_held) in candidates.items():
            fit_set, fit_held = list(fit_set), list(fit_held)
            if settings.use_steps:
                fit_set += list(step_train)
                fit_held += [None] * len(step_train)
            free = auto_free(current, fit_set, settings.candidates, bounds=bounds, held=fit_held)
            fit = fit_trials(current, fit_set, free=free, bounds=bounds, held=fit_held,
                             delay_rounds=settings.delay_rounds)
            ok = fit.status in (st.OK, st.AT_BOUND)
            sse = held_out_sse(fit.params, test, bounds) if ok else float("inf")
            step = step_sses(fit.params, step_test) if ok else [float("inf")] * len(step_test)
            guard = not settings.step_guard or step_guard_passes(step0, step, settings.step_tolerance)
            logger.info("%s round %d, %s held: freed %s, %s, held-out SSE %.4g, step SSE %.4g (round 0: "
                        "%.4g)%s", subject, r, hold, ",".join(free), fit.status, sse, float(np.sum(step)),
                        float(np.sum(step0)), "" if guard else ", fails the step guard")
            tried[hold] = (sse, free, fit, float(np.sum(step)), guard)
        # a refit that passes the guard and predicts the held-out trials first, then the lower held-out SSE
        hold = min(tried, key=lambda h: (not (tried[h][4] and np.isfinite(tried[h][0])), tried[h][0]))
        sse, free, fit, step_sse, guard = tried[hold]
        extra = {"step_sse": step_sse, **trials_note, **rowargs}
        if not np.isfinite(sse):
            message = (f"round {r}: no refit predicts the held-out trials "
                       f"({'; '.join(f'{h}: {f.status} {f.message}' for h, (_, _, f, _, _) in tried.items())}); stopped")
            rounds.append(_row(subject, r, fit.params, free, fit.status, np.nan, np.nan, np.nan, False,
                               message=message, hold=hold, **extra))
            break
        gain = 1.0 - sse / best_sse if np.isfinite(best_sse) and best_sse > 0 else 1.0
        kept = bool(guard and gain > settings.min_gain)
        logger.info("%s round %d (%s held): freed %s, train SSE %.4g, held-out SSE %.4g (gain %.3g over round %d), "
                    "step SSE %.4g: %s", subject, r, hold, ",".join(free), fit.sse, sse, gain, best_round,
                    step_sse, "kept" if kept else "not kept")
        profile_sse = sum(float(p.sse) for _, p in have)
        why = "; ".join(filter(None, [
            f"profiles of trials {retried} retried" if retried else "",
            f"trials {left_out} left out of the profile-held refit" if left_out else "", fit.message]))
        rounds.append(_row(subject, r, fit.params, free, fit.status, fit.sse, sse, gain, kept, message=why,
                           profile_sse=profile_sse, hold=hold, **extra))
        if not guard:
            message = (f"round {r}: every refit raises the step trials' SSE by more than step_tolerance = "
                       f"{settings.step_tolerance:g} of round 0's; stopped")
            break
        if not kept:
            message = f"round {r} did not lower the held-out SSE by more than {settings.min_gain:g}; stopped"
            break
        best, best_sse, best_round, current = fit.params, sse, r, fit.params
    else:
        message = f"stopped after max_iter = {settings.max_iter} rounds"
    for row in rounds:
        row["kept"] = row["round"] == best_round
    return JointResult(best, rounds, best_round, message)


# ---- the controller that makes the profiles most probable (criterion: likelihood) ---------------------------

def profile_criterion(params: NMMParams, trials: Sequence[Trial], fit_profile: Callable) -> float:
    """Sum over ``trials`` of their ``full`` profiles' REML criterion with ``params`` (``-2 log`` restricted
    likelihood, :mod:`humanjoint.profiles.reml`); ``inf`` when a profile is not ``ok``.

    The criterion is the probability of the angle data under the NMM with ``params``, a smooth k(t) of
    REML's smoothness and an unknown torque of REML's level, the profile integrated out: constants that make
    the data likelier with a k(t) no rougher and a torque no larger are the better controller. Unlike a
    profile's SSE it does not reward a k(t) bent to cover a wrong controller, since bending costs prior
    probability and what a smooth k(t) cannot cover lands on the torque, whose level the criterion prices.
    """
    total = 0.0
    for trial in trials:
        profile = fit_profile(params, trial)
        value = (getattr(profile, "noise", None) or {}).get("reml_criterion", float("nan"))
        if profile is None or profile.status != st.OK or not np.isfinite(value):
            return float("inf")
        total += float(value)
    return total


def step_criterion(params: NMMParams, steps: Sequence[Trial], bounds: Mapping | None = None
                   ) -> tuple[float, NMMParams]:
    """The step trials' ``-2 log`` likelihood under ``params``' controller, ``n log(SSE / n)`` (Gaussian, its
    variance estimated), with K0 and B0 refitted (thesis Section 2.6.1: the step fit's own constants, which a
    new controller changes), and the constants with them; ``(inf, params)`` when the fit fails, ``(0, params)``
    without step trials.

    A step response shows the loop gain, the visual delay and the channel weights' sum
    (docs/methods/controller.md, "The step guard"), what the disturbance profiles alone leave free.
    """
    if not steps:
        return 0.0, params
    fit = fit_trials(params, steps, free=("K0", "B0"), bounds=bounds)
    if fit.status not in (st.OK, st.AT_BOUND) or not np.isfinite(fit.sse) or fit.sse <= 0:
        return float("inf"), params
    return float(fit.n_samples * np.log(fit.sse / fit.n_samples)), fit.params


def _to_vector(params: NMMParams) -> np.ndarray:
    """The likelihood scheme's coordinates: log(G Kp), log(G Ki), log(G Kd), tau_p, tau_v, w_p, w_v."""
    G = params.G
    return np.array([np.log(G * params.Kp), np.log(G * params.Ki), np.log(G * params.Kd),
                     params.tau_p, params.tau_v, params.w_p, params.w_v])


def _from_vector(params: NMMParams, x: np.ndarray) -> NMMParams:
    return params.replace(G=1.0, Kp=float(np.exp(x[0])), Ki=float(np.exp(x[1])), Kd=float(np.exp(x[2])),
                          tau_p=float(x[3]), tau_v=float(x[4]), w_p=float(x[5]), w_v=float(x[6]))


def identify_by_likelihood(params: NMMParams, disturbance: Sequence[Trial], steps: Sequence[Trial],
                           fit_profile: Callable[[NMMParams, Trial], object], *, settings: JointSettings | None = None,
                           bounds: Mapping | None = None, logger: logging.Logger | None = None) -> JointResult:
    """The controller constants that maximize the training trials' profile likelihood, judged on held-out trials.

    1. The disturbance trials are split as in :func:`identify_controller` (:func:`split_trials`).
    2. From the step constants, Nelder-Mead moves :data:`LIKELIHOOD_FREE` (within :data:`.constants.DEFAULT_BOUNDS`
       or ``bounds``) to minimize :func:`profile_criterion` over the training trials, plus with
       ``likelihood_steps`` the step trials' :func:`step_criterion` (their K0 and B0 refitted each time),
       ``max_evals`` times at most. One problem: the controller and every training trial's k(t), B and torque
       together.
    3. The held-out trials' :func:`profile_criterion` with the result is compared with the step constants'
       (their profiles are fitted, the constants are not): the result is kept only if it lowers it by more
       than ``min_gain`` of its magnitude, and, with ``step_guard``, passes :func:`step_guard_passes`.

    ``fit_profile(params, trial)`` must fit the ``full`` profile with the ``reml`` regularization (it carries the
    criterion). Returns round 0 (the step constants) and round 1 (the likelihood's) as rows of
    :data:`JOINT_COLUMNS`; ``train_sse``, ``heldout_sse`` hold the criteria there (``hold``: ``likelihood``).
    """
    from scipy.optimize import minimize

    from .constants import resolve_bounds

    settings = settings or JointSettings()
    logger = logger or log
    subject = disturbance[0].subject if disturbance else ""
    train, test = split_trials(disturbance)
    step_test = list(steps) if settings.step_guard else []
    rowargs = {"train": train, "test": test, "step_test": step_test}
    if not test:
        msg = "fewer than two disturbance trials: no held-out trial to judge a refit by; step constants kept"
        return JointResult(params, [_row(subject, 0, params, (), st.OK, np.nan, np.nan, 0.0, True, message=msg,
                                         **rowargs)], 0, msg)
    lo, hi = resolve_bounds(LIKELIHOOD_FREE, bounds)
    box = dict(zip(LIKELIHOOD_FREE, zip(lo, hi)))

    def inside(p: NMMParams) -> bool:
        return all(box[k][0] <= getattr(p, k) <= box[k][1] for k in LIKELIHOOD_FREE)

    evals = [0]

    def objective(x: np.ndarray) -> float:
        evals[0] += 1
        p = _from_vector(params, x)
        if not inside(p):
            return float("inf")
        value = profile_criterion(p, train, fit_profile)
        if settings.likelihood_steps and np.isfinite(value):
            value += step_criterion(p, steps, bounds)[0]
        logger.debug("%s likelihood evaluation %d: %.6g", subject, evals[0], value)
        return value

    x0 = _to_vector(params)
    base_train = profile_criterion(params, train, fit_profile)
    if settings.likelihood_steps:
        base_train += step_criterion(params, steps, bounds)[0]
    base_test = profile_criterion(params, test, fit_profile)
    step0 = step_sses(params, step_test)
    rows = [_row(subject, 0, params, (), st.OK, base_train, base_test, 0.0, True, hold="likelihood",
                 step_sse=float(np.sum(step0)), message="step-fitted constants", **rowargs)]
    if not (np.isfinite(base_train) and np.isfinite(base_test)):
        msg = "a profile with the step constants is not ok: no likelihood to start from; step constants kept"
        rows[0]["message"] = msg
        return JointResult(params, rows, 0, msg)
    simplex = np.vstack([x0] + [x0 + np.eye(len(x0))[i] * LIKELIHOOD_STEP[name]
                                for i, name in enumerate(LIKELIHOOD_FREE)])
    fit = minimize(objective, x0, method="Nelder-Mead",
                   options={"maxfev": settings.max_evals, "initial_simplex": simplex, "xatol": 1e-3, "fatol": 0.5})
    found = _from_vector(params, fit.x)
    if settings.likelihood_steps:  # the step fit's own K0 and B0 under the new controller
        found = step_criterion(found, steps, bounds)[1]
    train_value = float(fit.fun)
    test_value = profile_criterion(found, test, fit_profile)
    step = step_sses(found, step_test)
    guard = not settings.step_guard or step_guard_passes(step0, step, settings.step_tolerance)
    gain = (base_test - test_value) / abs(base_test) if np.isfinite(test_value) else float("-inf")
    kept = bool(np.isfinite(test_value) and guard and gain > settings.min_gain)
    status = st.OK if fit.success else st.NOT_CONVERGED
    note = (f"Nelder-Mead {'converged' if fit.success else 'stopped'} after {fit.nfev} evaluations "
            f"({fit.message}); training criterion {base_train:.6g} -> {train_value:.6g}, held-out "
            f"{base_test:.6g} -> {test_value:.6g}")
    if not guard:
        note += "; fails the step guard"
    logger.info("%s likelihood: %s: %s", subject, note, "kept" if kept else "not kept")
    rows.append(_row(subject, 1, found, LIKELIHOOD_FREE, status, train_value, test_value, gain, kept,
                     hold="likelihood", step_sse=float(np.sum(step)), message=note, **rowargs))
    best_round = 1 if kept else 0
    for row in rows:
        row["kept"] = row["round"] == best_round
    message = note + ("" if kept else "; the held-out criterion did not improve by more than min_gain"
                      + ("" if guard else " or the step guard failed") + ": step constants kept")
    return JointResult(found if kept else params, rows, best_round, message)
