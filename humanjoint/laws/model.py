"""A predictive stiffness model from its training trials: screen, closed-loop refit, 3 % rule (thesis 5.2-5.3).

:func:`fit_law` runs the three steps of thesis Section 5.2 on one model's
training trials, and a fourth:

1. **screen** (Eq. 5.1): the optimized k(i) of every training trial
   (Chapter 4 profile) against the candidate library evaluated on the
   measured signals one step earlier, by a selection method of
   :data:`humanjoint.laws.methods.SCREENS` whose size the data choose
   (blocked cross-validation by default, :mod:`humanjoint.laws.base`);
2. **closed-loop refit**: the screened terms' coefficients minimizing the
   NMM's SSE summed over the training trials with the law in the loop
   (:mod:`humanjoint.laws.closed_loop`; the thesis's ``nlinfit`` on stacked errors);
3. **3 % rule** (Eq. 5.2, :mod:`humanjoint.laws.selectors`), refitting after each drop;
4. **the subject's controller**: the law's coefficients refitted together with
   the controller constants the training and step trials identify
   (:func:`joint_controller`); a law that is no law of its data is ``degenerate``.

Which samples the screen uses -- a deviation from the thesis, which fitted
all 1000 -- is a rule of :mod:`humanjoint.laws.samples` (``laws.screen.samples``):
where |theta| is small, k barely moves theta, so the optimized k there is not
identified by the data and can be wild (e.g. spikes in the first 0.2 s); and
over the first seconds the optimized k carries the early high-magnitude swing
of thesis Fig. 4.1 that no law of the signals explains. The refit and the
3 % rule score whole trials, as the thesis did, so every number reported is
on the full trial.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import status as st
from ..io.trial import Trial
from ..nmm import NMMParams, StiffnessLaw
from ..nmm.params import K_MAX, K_MIN
from .base import Screen, run_screen
from .closed_loop import NFEV_PER_COEFFICIENT, PRUNE_TOL, ClosedLoop, RefitResult, refit
from .decisions import decide_controller, decision_row, screen_decisions
from .library import Library, lagged, trial_signals
from .methods import SCREENS, SELECTORS, make_screen
from .samples import MIN_ABS_THETA_RAD, SKIP_S, SampleRule, Source, check_enough, select
from .selectors import THRESHOLD, PruneResult
from .uncertainty import make_standard_errors

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrainingTrial:
    """One training trial of a model.

    Attributes
    ----------
    params : NMMParams
        The subject's fitted constants (the law replaces K0; B0 and the rest are used as they are).
    trial : Trial
        The 50 Hz trial.
    k : ndarray, shape (N,)
        Optimized stiffness k(i) of the trial (Chapter 4) [N m/rad].
    K_const : float
        The trial's optimized constant stiffness [N m/rad] (a refit start).
    identifiable : ndarray of bool, shape (N,), optional
        Where the profile's band says k(i) is determined by the data (Chapter 4's
        ``identifiable`` column); the screen's ``samples: identifiable`` reads it.
    """

    params: NMMParams
    trial: Trial
    k: np.ndarray
    K_const: float
    identifiable: np.ndarray | None = None
    #: the profile's 95 % band, shape (N, 2): ``k_lo``, ``k_hi`` [N m/rad]; None without one
    k_band: np.ndarray | None = None
    #: status of the trial's constant fit (its SSE_const is the law's yardstick)
    const_status: str = st.OK


@dataclass(frozen=True)
class ScreenSettings:
    """How the screen is run (config ``laws.screen``).

    ``method`` (default: the :data:`humanjoint.laws.methods.SCREENS` default) and
    its own settings ``options`` (``rule``, ``criterion``, ``max_terms``, ...; the
    constructor's defaults for what is missing) go to
    :func:`humanjoint.laws.methods.make_screen`. ``samples``,
    ``min_abs_theta_rad``, ``skip_s``: the sample rule (:class:`humanjoint.laws.samples.SampleRule`):
    ``abs_theta`` (|theta| >= min_abs_theta_rad), ``identifiable`` (those the
    profile's band marks so, Chapter 4), ``band`` (every sample with a band,
    weighted by the inverse square of its width) or ``all``.
    """

    method: str = field(default_factory=lambda: SCREENS.default())
    min_abs_theta_rad: float = MIN_ABS_THETA_RAD
    skip_s: float = SKIP_S
    options: dict = field(default_factory=dict)
    samples: str = "abs_theta"

    def __post_init__(self) -> None:
        self.sample_rule  # noqa: B018 (checks the rule)
        make_screen(self.method, **self.options)  # checks the method and its settings

    @property
    def sample_rule(self) -> SampleRule:
        return SampleRule(self.samples, self.min_abs_theta_rad, self.skip_s)


#: Controller constants the joint refit tries to free, in order (docs/methods/chapter2-3.md): the damping
#: and gain the step fit sets, then what only a disturbance shows (the proprioceptive weight and delay),
#: the visual delay (the step trials see the target late by it), then the integral and proportional gains
#: (G scales all three PID gains; with Kd held they separate). Kd acts with B0 as a sum on steps; w_v only
#: splits the sum W = w_p + w_v that the steps' steady state already sets once w_p is free.
CONTROLLER_CANDIDATES = ("B0", "G", "w_p", "tau_p", "tau_v", "Ki", "Kp")


class TooManyTerms(ValueError):
    """The screen kept more terms than the closed loop is asked to weigh (``fit_law(max_refit_terms=...)``)."""

    def __init__(self, screen, limit: int) -> None:
        super().__init__(f"the screen kept {len(screen.terms_)} terms, more than the {limit} the closed loop weighs")
        self.screen = screen


@dataclass(frozen=True)
class ControllerSettings:
    """The joint refit of the law and its subject's controller constants (config ``laws.controller``).

    ``free``: the constants to fit with the law, or ``"auto"``: of
    :data:`CONTROLLER_CANDIDATES` those the identifiability check admits (each
    added in turn and kept when the joint fit stays ``ok``: identifiable, off its
    bounds); ``()`` for none (the subject's step-fitted constants are kept).
    ``skip_s``: seconds at the start of each disturbance trial left out of the
    fitted SSE (the early stiffness swing no law explains).
    ``decide``: none, ``auto`` and a listed ``free`` weighed by held-out
    prediction (:func:`humanjoint.laws.decisions.decide_controller`); False: ``free`` as stated.
    """

    free: tuple | str = "auto"
    candidates: tuple = CONTROLLER_CANDIDATES
    skip_s: float = SKIP_S
    bounds: dict = field(default_factory=dict)
    decide: bool = True
    #: the standard-error method of the freed constants (config ``laws.se``; None: the registry's default)
    se: object = None


@dataclass
class LawFit:
    """Everything :func:`fit_law` did.

    Attributes
    ----------
    screen : Screen           the fitted screen (``terms_ coef_ stderr_``, SI)
    aliases : dict            library terms left out as duplicates (term -> the kept one)
    n_samples : int           samples the screen used
    start : RefitResult       closed-loop refit of the screened terms
    pruned : PruneResult      the 3 % rule's history and final law
    seconds : dict            wall time per step [s]
    """

    screen: Screen
    aliases: dict
    n_samples: int
    start: RefitResult
    pruned: PruneResult
    seconds: dict
    #: the joint refit of the law with its subject's controller constants (None when not run)
    joint: object = None
    #: rows of the controller choice: ``constant chosen status``
    controller_rows: list = field(default_factory=list)
    #: the subject's constants the final law was fitted with, when the controller step changed them
    #: (the joint refit's; the first joint refit's when the last one failed), else None
    params: NMMParams | None = None
    #: ``degenerate`` when the law is no law of the data (:func:`degenerate_reason`), else None
    verdict: str | None = None
    verdict_reason: str = ""
    #: decisions.csv rows (:mod:`humanjoint.laws.decisions`)
    decisions: list = field(default_factory=list)
    #: the screen settings the law was screened with (``skip_s`` and ``samples`` as decided; None: as stated)
    screen_settings: ScreenSettings | None = None

    @property
    def final(self) -> RefitResult:
        joint = self.joint
        if joint is not None and joint.status == st.OK:
            return joint.refit
        return self.pruned.final

    @property
    def status(self) -> str:
        return self.verdict or self.final.status


def screen_sources(training: Sequence[TrainingTrial], delay: int = 1) -> list[Source]:
    """Eq. 5.1's rows of every training trial: k(i) against the signals at i - delay (the law's delay)."""
    sources = []
    for item in training:
        trial = item.trial
        n = min(trial.n, item.k.size)
        y, z = lagged(item.k[:n], trial_signals(trial.head(n)), delay)
        sources.append(Source(f"{trial.subject} trial {trial.number}", trial.t[delay:n], y, z, theta=z[:, 0],
                              identifiable=None if item.identifiable is None else item.identifiable[delay:n],
                              band=None if item.k_band is None else item.k_band[delay:n]))
    return sources


def screen_samples(training: Sequence[TrainingTrial], settings: ScreenSettings, delay: int = 1,
                   with_segments: bool = False):
    """Eq. 5.1's data: k(i) of every training trial against the signals at i - delay, the rows the
    sample rule of ``settings`` keeps (:func:`humanjoint.laws.samples.select`).

    Returns ``(y, z)``: ``y`` shape (n,) [N m/rad], ``z`` shape (n, 7) SI; with
    ``with_segments``, also ``weights`` and ``segments`` (:class:`humanjoint.laws.samples.Samples`).
    """
    samples = select(screen_sources(training, delay), settings.sample_rule)
    if with_segments:
        return samples.y, samples.z, samples.weights, samples.segments
    return samples.y, samples.z


def _rank(result: RefitResult) -> tuple[int, float]:
    """Order of preference: ok first, then anything not diverged, then by SSE."""
    order = {st.OK: 0, st.PINNED: 1, st.NOT_CONVERGED: 1}.get(result.status, 2)
    return order, result.sse if np.isfinite(result.sse) else np.inf


def fit_law(training: Sequence[TrainingTrial], *, library: Library | None = None,
            screen: ScreenSettings | None = None, threshold: float = THRESHOLD, keep_constant: bool = True,
            k_bounds: tuple[float, float] = (K_MIN, K_MAX), nfev_per_term: int = NFEV_PER_COEFFICIENT,
            selector: str | None = None, selector_options: Mapping | None = None,
            controller: ControllerSettings | None = None,
            steps: Sequence[Trial] = (), max_refit_terms: int | None = None, se=None,
            decide_samples: Mapping | None = None) -> LawFit:
    """Screen, refit in closed loop and prune a law on the training trials (thesis Section 5.2).

    Parameters
    ----------
    training : sequence of TrainingTrial
    library : Library, optional
        Candidate terms (docs/model.md defaults).
    screen : ScreenSettings, optional
    threshold : float
        Eq. 5.2's threshold (0.03).
    keep_constant : bool
        The constant term is never dropped (every law of thesis Table 5.5 has one).
    k_bounds : (float, float)
        The law's output is clipped to these [N m/rad] (Eq. 4.3).
    nfev_per_term : int
        Closed-loop residual evaluations allowed per coefficient in each refit.
    selector : str, optional
        How the refitted law is cut (:data:`humanjoint.laws.methods.SELECTORS`; its default, the 3 % rule),
        with its own settings ``selector_options`` (besides ``threshold``).
    controller : ControllerSettings, optional
        After the cut, the law's coefficients refitted together with its
        subject's controller constants on the training trials and ``steps``
        (:func:`humanjoint.laws.closed_loop.refit_with_controller`); None: not done.
    steps : sequence of Trial
        The training subject's step trials (the joint refit's other evidence).
    max_refit_terms : int, optional
        Raise :class:`TooManyTerms` instead of refitting a screened law of more
        terms (the 3 % rule refits every term's reduced law in every round).
    se : humanjoint.laws.uncertainty.StandardErrors, optional
        How the standard errors of the screen's and the refits' coefficients and of the freed
        constants allow for autocorrelated residuals (config ``laws.se``; None: the registry's default,
        :data:`humanjoint.laws.methods.SE_METHODS`).
    decide_samples : mapping, optional
        Alternatives of the screen's ``skip_s`` and ``samples`` weighed by held-out
        prediction before the screen (:func:`humanjoint.laws.sample_decision.decide_samples`;
        config ``laws.screen.decide``); None or empty: ``screen`` as stated.

    Returns
    -------
    LawFit
    """
    training = list(training)
    if not training:
        raise ValueError("fit_law: no training trials")
    library = library or Library()
    screen = screen or ScreenSettings()
    se = se or make_standard_errors()
    if controller is not None:
        controller = dataclasses.replace(controller, se=se)
    seconds = {}
    sample_rows = []
    if decide_samples and any(decide_samples.values()):
        from .sample_decision import decide_samples as decide

        t0 = time.perf_counter()
        screen, sample_rows = decide(training, screen, dict(decide_samples), library.terms,
                                     keep_constant=keep_constant, k_bounds=k_bounds, nfev_per_term=nfev_per_term)
        seconds["samples"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    samples = select(screen_sources(training), screen.sample_rule)
    check_enough(samples, screen.sample_rule)
    fitted, terms, aliases = run_screen(samples, library.terms, screen.method, screen.options, keep_constant, se=se)
    seconds["screen"] = time.perf_counter() - t0
    if max_refit_terms is not None and len(fitted.terms_) > max_refit_terms:
        fitted.seconds_ = seconds["screen"]
        raise TooManyTerms(fitted, max_refit_terms)
    log.info("screen (%s) on %d samples, %d candidate terms (%d aliases left out): %s", screen.method, samples.n,
             len(terms), len(aliases), ", ".join(f"{t} {c:.4g}" for t, c in zip(fitted.terms_, fitted.coef_)))

    cases = [ClosedLoop(item.params, item.trial, k_bounds=k_bounds) for item in training]
    K_start = float(np.mean([item.K_const for item in training]))

    def fit(terms_, start_):
        return refit(terms_, start_, cases, k_bounds=k_bounds, max_nfev=nfev_per_term * max(len(terms_), 1),
                     tol=PRUNE_TOL, se=se)

    def constant_start(terms_):
        return [K_start if t == "1" else 0.0 for t in terms_]

    t0 = time.perf_counter()
    starts = [fit(fitted.terms_, fitted.coef_)]
    if "1" in fitted.terms_:
        starts.append(fit(fitted.terms_, constant_start(fitted.terms_)))
    start = min(starts, key=_rank)
    seconds["refit"] = time.perf_counter() - t0
    log.info("closed-loop refit of the screened law: %s, SSE %.5g (starts: %s)", start.status, start.sse,
             ", ".join(f"{r.status} {r.sse:.5g}" for r in starts))

    # the subject's controller, fitted with the screened law before the 3 % rule weighs its terms: a term that
    # only makes up for a damping, gain or delay off the subject's would otherwise pass the rule
    joint, controller_rows, decided = None, [], [decision_row("controller.free", "none", "stated")]
    if controller is not None and controller.free != () and start.status == st.OK:
        t0 = time.perf_counter()
        decision = decide_controller(start.law, training, steps, controller, k_bounds, nfev_per_term)
        joint, controller_rows, decided = decision.joint, decision.rows, decision.table
        seconds["controller"] = time.perf_counter() - t0
        if joint is not None and joint.status == st.OK:
            training = [dataclasses.replace(item, params=joint.params) for item in training]
            cases[:] = [ClosedLoop(item.params, item.trial, k_bounds=k_bounds) for item in training]
            start = fit(joint.refit.law.terms, joint.refit.law.coefficients)
            log.info("refitted with the controller (%s): %s", ", ".join(joint.values),
                     {k: round(v, 4) for k, v in joint.values.items()})

    def refit_without(current: RefitResult, term: str) -> RefitResult:
        keep = [i for i, t in enumerate(current.law.terms) if t != term]
        terms_ = [current.law.terms[i] for i in keep]
        result = fit(terms_, [current.law.coefficients[i] for i in keep])
        if result.status == st.DIVERGED and "1" in terms_:
            result = min([result, fit(terms_, constant_start(terms_))], key=_rank)
        return result

    t0 = time.perf_counter()
    chooser = SELECTORS.create(selector or SELECTORS.default(), threshold=threshold,
                               protected=("1",) if keep_constant else (), **dict(selector_options or {}))
    pruned = chooser.select(start, refit_without)
    seconds["prune"] = time.perf_counter() - t0
    final = pruned.final
    log.info("3 %% rule: %d of %d terms kept, %s, SSE %.5g: %s", len(final.law.terms), len(start.law.terms),
             final.status, final.sse, ", ".join(f"{t} {c:.4g}" for t, c in final.law.to_dict().items()))
    if final.status != st.OK:
        log.warning("the final law is %s on the training trials: %s", final.status, final.message)
    out = LawFit(screen=fitted, aliases=aliases, n_samples=samples.n, start=start, pruned=pruned, seconds=seconds)
    if joint is not None and joint.status == st.OK and final.status == st.OK:
        # the cut law and the constants chosen above, refitted together once more
        t0 = time.perf_counter()
        chosen = ControllerSettings(free=tuple(joint.values), skip_s=controller.skip_s, bounds=controller.bounds,
                                    se=se)
        out.joint, _ = joint_controller(final.law, training, steps, chosen, k_bounds, nfev_per_term)
        seconds["controller"] += time.perf_counter() - t0
        # the cut law was fitted with the first refit's constants: it keeps them if the last refit fails
        out.params = out.joint.params if out.joint is not None and out.joint.status == st.OK else joint.params
    else:
        out.joint = joint if joint is not None and joint.status != st.OK else None
        if joint is not None and joint.status == st.OK:
            out.params = joint.params
    out.controller_rows = controller_rows
    out.decisions = [*sample_rows, *screen_decisions(fitted, getattr(fitted, "rule", "")), *decided]
    out.screen_settings = screen
    out.verdict_reason = degenerate_reason(out, training, k_bounds)
    if out.verdict_reason:
        out.verdict = st.DEGENERATE
        log.warning("the law is degenerate: %s", out.verdict_reason)
    return out


def joint_controller(law, training: Sequence[TrainingTrial], steps: Sequence[Trial], settings: ControllerSettings,
                     k_bounds, nfev_per_term: int):
    """The law refitted with its subject's controller constants; returns (JointResult or None, choice rows)."""
    from .closed_loop import refit_with_controller

    subjects = {item.trial.subject for item in training}
    if len(subjects) > 1:
        log.info("controller refit skipped: the training trials belong to %d subjects", len(subjects))
        return None, []
    params = training[0].params
    dist = [item.trial for item in training]

    def run(free):
        return refit_with_controller(law.terms, law.coefficients, params, dist, steps, free=free,
                                     bounds=settings.bounds, k_bounds=k_bounds, skip_s=settings.skip_s,
                                     max_nfev=nfev_per_term * (len(law.terms) + len(free)), se=settings.se)

    if settings.free != "auto":
        result = run(tuple(settings.free))
        rows = [{"constant": k, "chosen": True, "status": result.status} for k in settings.free]
        return result, rows
    # all candidates at once first: where every one is identified and off its bounds, that is the answer the
    # one-at-a-time search below would end with (its last fit is this one), at a seventh of the cost
    together = run(tuple(settings.candidates))
    if together.status == st.OK:
        log.info("controller constants the training data identify with the law: all of %s", settings.candidates)
        return together, [{"constant": k, "chosen": True, "status": st.OK} for k in settings.candidates]
    chosen, rows, best = [], [], None
    for name in settings.candidates:
        trial = run((*chosen, name))
        rows.append({"constant": name, "chosen": trial.status == st.OK, "status": trial.status})
        if trial.status == st.OK:
            chosen.append(name)
            best = trial
    log.info("controller constants the training data identify with the law: %s", chosen or "none")
    return best, rows


def degenerate_reason(fit: LawFit, training: Sequence[TrainingTrial], k_bounds) -> str:
    """Why a law is no law of its data ('' when it is one): its trials' constant fits are not ok, or it does
    no better than each training trial's own constant stiffness (median improvement <= 0)."""
    from .closed_loop import score_law

    bad = [f"trial {item.trial.number} {item.const_status}" for item in training if item.const_status != st.OK]
    if bad:
        return "the constant fits it is measured against are not ok: " + ", ".join(bad)
    if fit.final.status not in (st.OK,):
        return ""
    gains = []
    for item, sse in zip(training, fit.final.score.sse):
        const = StiffnessLaw(("1",), (float(np.clip(item.K_const, *k_bounds)),), *k_bounds)
        base = score_law(const, [(item.params, item.trial)]).sse[0]
        gains.append(1.0 - sse / base if np.isfinite(base) and base > 0 else np.nan)
    if np.all(np.isfinite(gains)) and np.median(gains) <= 0:
        return f"no better than a constant stiffness on its training trials (median improvement {np.median(gains):.3g})"
    return ""
