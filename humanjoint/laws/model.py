"""A predictive stiffness model from its training trials: screen, closed-loop refit, 3 % rule (thesis 5.2-5.3).

:func:`fit_law` runs the three steps of thesis Section 5.2 on one model's
training trials:

1. **screen** (Eq. 5.1): the optimized k(i) of every training trial
   (Chapter 4 profile) against the candidate library evaluated on the
   measured signals one step earlier, by a selection method of
   :mod:`humanjoint.laws.screen`;
2. **closed-loop refit**: the screened terms' coefficients minimizing the
   NMM's SSE summed over the training trials with the law in the loop
   (:mod:`humanjoint.laws.closed_loop`; the thesis's ``nlinfit`` on stacked errors);
3. **3 % rule** (Eq. 5.2, :mod:`humanjoint.laws.selectors`), refitting after each drop.

Which samples the screen uses -- a deviation from the thesis, which fitted
all 1000: where |theta| is small, k barely moves theta, so the optimized k
there is not identified by the data and can be wild (e.g. spikes in the
first 0.2 s); and over the first seconds the optimized k carries the early
high-magnitude swing of thesis Fig. 4.1 that no law of the signals explains.
The screen therefore uses only samples with ``|theta| >= min_abs_theta_rad``
(0.05 rad, the threshold of the Chapter 4 recovery report) after the first
``skip_s`` seconds (3 s). The refit and the 3 % rule score whole trials, as
the thesis did, so every number reported is on the full trial.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from .. import status as st
from ..io.trial import Trial
from ..nmm import NMMParams
from ..nmm.params import K_MAX, K_MIN
from .base import Screen
from .closed_loop import NFEV_PER_COEFFICIENT, ClosedLoop, RefitResult, refit
from .library import Library, design, drop_aliases, lagged, trial_signals
from .methods import SELECTORS, make_screen
from .selectors import THRESHOLD, PruneResult

log = logging.getLogger(__name__)

#: Screening sample selection (module docstring): |theta| threshold [rad] and
#: seconds skipped at the start of each trial (the early swing of thesis Fig. 4.1).
MIN_ABS_THETA_RAD = 0.05
SKIP_S = 3.0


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


#: the rules :class:`ScreenSettings` ``samples`` may name
SAMPLE_RULES = ("abs_theta", "identifiable")


@dataclass(frozen=True)
class ScreenSettings:
    """How the screen is run (config ``laws.screen``).

    ``method`` and the method's own settings (``criterion``, ``max_terms``, ...)
    go to :func:`humanjoint.laws.methods.make_screen`.
    """

    method: str = "stepwise"
    min_abs_theta_rad: float = MIN_ABS_THETA_RAD
    skip_s: float = SKIP_S
    options: dict = field(default_factory=lambda: {"criterion": "bic", "max_terms": 12})
    #: which samples are identifiable: ``abs_theta`` (|theta| >= min_abs_theta_rad) or
    #: ``identifiable`` (the profile's band, Chapter 4)
    samples: str = "abs_theta"

    def __post_init__(self) -> None:
        if self.samples not in SAMPLE_RULES:
            raise ValueError(f"samples must be one of {', '.join(SAMPLE_RULES)}, got {self.samples!r}")
        if not self.min_abs_theta_rad >= 0:
            raise ValueError(f"min_abs_theta_rad must be >= 0, got {self.min_abs_theta_rad!r}")
        if not self.skip_s >= 0:
            raise ValueError(f"skip_s must be >= 0, got {self.skip_s!r}")
        make_screen(self.method, **self.options)  # checks the method and its settings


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

    @property
    def final(self) -> RefitResult:
        return self.pruned.final

    @property
    def status(self) -> str:
        return self.final.status


def screen_samples(training: Sequence[TrainingTrial], settings: ScreenSettings, delay: int = 1):
    """Eq. 5.1's data: k(i) of every training trial against the signals at i - delay.

    Returns ``(y, z)``: ``y`` shape (n,) [N m/rad], ``z`` shape (n, 7) SI, the
    rows where ``|theta(i - delay)| >= min_abs_theta_rad`` (or, with
    ``samples: identifiable``, where the profile marks k(i) identifiable) and
    ``t(i) >= skip_s``.
    """
    ys, zs = [], []
    for item in training:
        trial = item.trial
        n = min(trial.n, item.k.size)
        y, z = lagged(item.k[:n], trial_signals(trial.head(n)), delay)
        if settings.samples == "identifiable":
            if item.identifiable is None:
                raise ValueError(f"{trial.subject} trial {trial.number}: its profile has no identifiable column; "
                                 "screen with samples: abs_theta")
            seen = np.asarray(item.identifiable, dtype=bool)[delay:n]
        else:
            seen = np.abs(z[:, 0]) >= settings.min_abs_theta_rad
        keep = seen & (trial.t[delay:n] >= settings.skip_s - 1e-9)
        ys.append(y[keep])
        zs.append(z[keep])
    return np.concatenate(ys), np.vstack(zs)


def _rank(result: RefitResult) -> tuple[int, float]:
    """Order of preference: ok first, then anything not diverged, then by SSE."""
    order = {st.OK: 0, st.PINNED: 1, st.NOT_CONVERGED: 1}.get(result.status, 2)
    return order, result.sse if np.isfinite(result.sse) else np.inf


def fit_law(training: Sequence[TrainingTrial], *, library: Library | None = None,
            screen: ScreenSettings | None = None, threshold: float = THRESHOLD, keep_constant: bool = True,
            k_bounds: tuple[float, float] = (K_MIN, K_MAX), nfev_per_term: int = NFEV_PER_COEFFICIENT,
            selector: str = "three_percent") -> LawFit:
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
    selector : str
        How the refitted law is cut (:data:`humanjoint.laws.methods.SELECTORS`; the 3 % rule).

    Returns
    -------
    LawFit
    """
    training = list(training)
    if not training:
        raise ValueError("fit_law: no training trials")
    library = library or Library()
    screen = screen or ScreenSettings()
    seconds = {}
    t0 = time.perf_counter()
    y, z = screen_samples(training, screen)
    if y.size < 10:
        raise ValueError(f"only {y.size} samples pass the screen's selection (|theta| >= "
                         f"{screen.min_abs_theta_rad} rad after {screen.skip_s} s); lower laws.screen.min_abs_theta_rad")
    terms, X, aliases = drop_aliases(list(library.terms), design(library.terms, z))
    options = dict(screen.options)
    options.setdefault("keep_constant", keep_constant)
    fitted = make_screen(screen.method, **options).fit(terms, X, y)
    seconds["screen"] = time.perf_counter() - t0
    log.info("screen (%s) on %d samples, %d candidate terms (%d aliases left out): %s", screen.method, y.size,
             len(terms), len(aliases), ", ".join(f"{t} {c:.4g}" for t, c in zip(fitted.terms_, fitted.coef_)))

    cases = [ClosedLoop(item.params, item.trial, k_bounds=k_bounds) for item in training]
    K_start = float(np.mean([item.K_const for item in training]))

    def fit(terms_, start_):
        return refit(terms_, start_, cases, k_bounds=k_bounds, max_nfev=nfev_per_term * max(len(terms_), 1))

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

    def refit_without(current: RefitResult, term: str) -> RefitResult:
        keep = [i for i, t in enumerate(current.law.terms) if t != term]
        terms_ = [current.law.terms[i] for i in keep]
        result = fit(terms_, [current.law.coefficients[i] for i in keep])
        if result.status == st.DIVERGED and "1" in terms_:
            result = min([result, fit(terms_, constant_start(terms_))], key=_rank)
        return result

    t0 = time.perf_counter()
    chooser = SELECTORS.create(selector, threshold=threshold, protected=("1",) if keep_constant else ())
    pruned = chooser.select(start, refit_without)
    seconds["prune"] = time.perf_counter() - t0
    final = pruned.final
    log.info("3 %% rule: %d of %d terms kept, %s, SSE %.5g: %s", len(final.law.terms), len(start.law.terms),
             final.status, final.sse, ", ".join(f"{t} {c:.4g}" for t, c in final.law.to_dict().items()))
    if final.status != st.OK:
        log.warning("the final law is %s on the training trials: %s", final.status, final.message)
    return LawFit(screen=fitted, aliases=aliases, n_samples=int(y.size), start=start, pruned=pruned, seconds=seconds)
