"""The contract every term-selection (screening) method shares (thesis Eq. 5.1).

A screen fits the optimized stiffness ``k(i)`` on candidate terms of the
signals one step earlier and keeps some of them. Every method is used the
same way, so that one is swapped for another by config (``laws.screen.method``,
:data:`humanjoint.laws.methods.SCREENS`)::

    screen = make_screen("stepwise", criterion="bic").fit(terms, X, y, weights)
    screen.terms_, screen.coef_, screen.stderr_

Fitted state lives in attributes ending in ``_`` (after :meth:`Screen.fit`):

``terms_`` : list of str
    Terms kept, in library order.
``coef_`` : ndarray
    Their least-squares coefficients in SI units (k in N m/rad).
``stderr_`` : ndarray
    Their standard errors, SI units: from the final (weighted) OLS fit with
    statsmodels, which assume independent residuals; :func:`run_screen` given
    a method of config ``laws.se`` replaces them by that method's (which allow
    for the autocorrelation of neighbouring k(i); :mod:`humanjoint.laws.uncertainty`)
    and keeps the OLS ones as ``stderr_iid_``.
``result_`` : statsmodels RegressionResults
    The final OLS/WLS fit on the kept terms (SI columns).
``history_`` : list of dict
    One entry per step of the search (what was added or removed, criterion).
``path_`` : list of dict
    Screens that build a path of candidate supports (:class:`PathScreen`):
    one entry per support weighed by the size rule (its terms, RSS, the rule's
    score), with ``chosen`` marking the one kept.

How large a screened law is, is decided by the data (:func:`choose_support`),
not by a cap: a path screen proposes nested or not nested supports of
growing size, and one **size rule** shared by every method picks one:

``bic`` / ``aic``
    ``n log(RSS/n) + c p`` with ``c = log n`` or 2, ``n`` the samples.
``bic_ess``
    The same with the **effective sample size** ``n_eff`` of the
    autocorrelated samples in place of ``n`` (``n_eff = n (1 - rho)/(1 + rho)``,
    ``rho`` the lag-1 autocorrelation of the residual of the largest support,
    pooled over the contiguous runs of samples): neighbouring k(i) of a 50 Hz
    profile are nearly the same number, and BIC with ``n`` counts them as
    independent evidence.
``cv``
    **Blocked cross-validation over time**: the samples (in time order, trial
    by trial) are cut into ``n_folds`` contiguous blocks; each support is
    refitted without a block and the samples next to it (a gap of the
    residual's decorrelation length) and scored on the block; the smallest
    support whose mean held-out error is within one standard error of the
    best is kept (the one-standard-error rule).

With a single imposed-position training trial (:attr:`PathScreen.held_out` ``interpolate``,
set by :func:`humanjoint.laws.position.fit_position_law`), contiguous blocks hold out angles the rest of the
trial never visits (a ramp-and-hold trial's first and last holds), so every
angle term would be judged on an extrapolation and the constant would win.
There the ``cv`` rule's folds are :func:`interpolation_folds` instead: many
short blocks dealt to the folds in turn, each scored only on its samples
whose inputs (the library's first-degree terms) lie inside the range of the
samples it is fitted on.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence

import numpy as np

#: Size rules shared by every path screen (module docstring).
SIZE_RULES = ("bic", "aic", "bic_ess", "cv")
#: Blocks of the blocked cross-validation (``cv``): five contiguous stretches of the samples.
N_FOLDS = 5


class Screen(ABC):
    """Common contract of the selection methods; ``fit`` returns self."""

    @abstractmethod
    def fit(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, weights: np.ndarray | None = None,
            segments: np.ndarray | None = None) -> Screen:
        """Select terms.

        Parameters
        ----------
        terms : sequence of str
            Candidate term names (one per column of ``X``), aliases removed
            (:func:`humanjoint.laws.library.drop_aliases`).
        X : ndarray, shape (n, len(terms))
            Term values in SI units.
        y : ndarray, shape (n,)
            Optimized stiffness k(i) [N m/rad].
        weights : ndarray, shape (n,), optional
            Sample weights (WLS); all ones when omitted.
        segments : ndarray of int, shape (n,), optional
            Label of the contiguous run of time each sample belongs to (a new
            label where the sample filter left a gap or a new trial starts);
            the rows are in time order within a run. Used by the size rules
            that account for autocorrelation (``bic_ess``, ``cv``); one run
            when omitted.
        """

    def _finish(self, terms: Sequence[str], X: np.ndarray, y: np.ndarray, w: np.ndarray, chosen: Sequence[int]):
        """Final statsmodels fit on the chosen columns (SI units) and the fitted attributes."""
        import statsmodels.api as sm  # here, not at import: the jobs that only read laws do not pay for it

        chosen = sorted(int(j) for j in chosen)
        result = sm.WLS(y, X[:, chosen], weights=w).fit()
        self.terms_ = [terms[j] for j in chosen]
        self.coef_ = np.asarray(result.params, dtype=float)
        self.stderr_ = np.asarray(result.bse, dtype=float)
        self.result_ = result
        return self

    def summary(self) -> list[dict]:
        """Rows ``term coefficient stderr`` of the screened law (SI units)."""
        return [{"term": t, "coefficient": float(c), "stderr": float(s)}
                for t, c, s in zip(self.terms_, self.coef_, self.stderr_)]


def check_max_terms(max_terms) -> int | None:
    """A screen's cap on its terms: an integer >= 1, or None for no cap."""
    if max_terms is not None and (isinstance(max_terms, bool) or not isinstance(max_terms, int) or max_terms < 1):
        raise ValueError(f"max_terms must be an integer >= 1 or unset, got {max_terms!r}")
    return max_terms


def as_weights(weights, n: int) -> np.ndarray:
    w = np.ones(n) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != (n,) or not np.all(np.isfinite(w)) or np.any(w < 0) or not w.sum() > 0:
        raise ValueError(f"weights must be {n} finite non-negative numbers, not all zero")
    return w * (n / w.sum())  # mean 1: the criterion counts samples as n


# ---- the size rules (module docstring) -------------------------------------------------

def _runs(segments: np.ndarray | None, n: int) -> np.ndarray:
    return np.zeros(n, dtype=np.int64) if segments is None else np.asarray(segments, dtype=np.int64)


def lag1_autocorrelation(residual: np.ndarray, segments: np.ndarray | None = None) -> float:
    """Lag-1 autocorrelation of a residual, pooled over the contiguous runs (pairs inside one run only)."""
    r = np.asarray(residual, dtype=float)
    seg = _runs(segments, r.size)
    same = seg[1:] == seg[:-1]
    if not same.any():
        return 0.0
    r = r - r.mean()
    num = float(np.sum(r[1:][same] * r[:-1][same]))
    den = float(np.sum(r**2))
    return float(np.clip(num / den, -0.99, 0.9999)) if den > 0 else 0.0


def effective_sample_size(residual: np.ndarray, segments: np.ndarray | None = None) -> float:
    """``n (1 - rho) / (1 + rho)`` with ``rho`` the pooled lag-1 autocorrelation (an AR(1) residual); at least 2."""
    rho = max(lag1_autocorrelation(residual, segments), 0.0)
    return max(2.0, residual.size * (1.0 - rho) / (1.0 + rho))


def cv_folds(n: int, segments: np.ndarray | None, residual: np.ndarray, n_folds: int = N_FOLDS):
    """Blocked folds: ``n_folds`` contiguous stretches of the rows, each with a gap on its sides.

    The gap is the residual's decorrelation length ``n / n_eff`` rows (at most
    a tenth of the samples), left out of the training rows next to the held-out
    block so that the nearly equal neighbours of its samples do not leak into the fit.
    Returns a list of ``(train_mask, test_mask)``. Not the reflex decision's
    :func:`humanjoint.paradigms.impedance.reflex_decision.trial_folds`: one block per fold, a data-decided gap.
    """
    gap = int(min(n // 10, np.ceil(n / effective_sample_size(residual, segments))))
    edges = np.linspace(0, n, n_folds + 1).round().astype(int)
    folds = []
    for a, b in zip(edges[:-1], edges[1:]):
        test = np.zeros(n, dtype=bool)
        test[a:b] = True
        train = np.ones(n, dtype=bool)
        train[max(0, a - gap):min(n, b + gap)] = False
        if train.sum() > 0 and test.sum() > 0:
            folds.append((train, test))
    return folds


#: short blocks per fold of the interpolation folds
BLOCKS_PER_FOLD = 5


def interpolation_folds(n: int, segments: np.ndarray | None, residual: np.ndarray, inputs: np.ndarray,
                        n_folds: int = N_FOLDS, blocks_per_fold: int = BLOCKS_PER_FOLD):
    """Folds that only ask for interpolation (module docstring): ``(train_mask, test_mask)`` pairs.

    The rows (in time order) are cut into ``n_folds * blocks_per_fold`` short
    blocks, block j held out in fold ``j mod n_folds``, with the gap of
    :func:`cv_folds` on each side; a held-out row is scored only where every
    column of ``inputs`` (shape (n, m), the raw first-degree signals) lies
    within the range of that column over the fold's training rows. Not
    :func:`humanjoint.paradigms.impedance.reflex_decision.trial_folds`, whose blocks are the same but whose
    gap is a fixed time (the reflex filter's memory) and whose test rows are not trimmed to the training range.
    """
    inputs = np.asarray(inputs, dtype=float).reshape(n, -1)
    n_blocks = n_folds * blocks_per_fold
    gap = int(min(n // (10 * blocks_per_fold), np.ceil(n / effective_sample_size(residual, segments))))
    edges = np.linspace(0, n, n_blocks + 1).round().astype(int)
    folds = []
    for f in range(n_folds):
        test = np.zeros(n, dtype=bool)
        train = np.ones(n, dtype=bool)
        for j in range(f, n_blocks, n_folds):
            a, b = edges[j], edges[j + 1]
            test[a:b] = True
            train[max(0, a - gap):min(n, b + gap)] = False
        if not train.any():
            continue
        if inputs.shape[1]:
            lo, hi = inputs[train].min(axis=0), inputs[train].max(axis=0)
            test &= np.all((inputs >= lo) & (inputs <= hi), axis=1)
        if test.any():
            folds.append((train, test))
    return folds


def _rss(A: np.ndarray, b: np.ndarray, cols: Sequence[int]) -> float:
    if not len(cols):
        return float(b @ b)
    coef, *_ = np.linalg.lstsq(A[:, list(cols)], b, rcond=None)
    r = b - A[:, list(cols)] @ coef
    return float(r @ r)


def _nested_order(supports: Sequence[Sequence[int]]) -> list[int] | None:
    """The column order when every support extends the one before it by one column (a forward path), else None."""
    order: list[int] = []
    for s in supports:
        extra = [j for j in s if j not in order]
        if len(s) != len(order) + len(extra) or len(extra) > 1 or not set(order) <= set(s):
            return None
        order += extra
    return order


def _cv_errors(supports, A, b, folds) -> np.ndarray:
    """Held-out mean squared error of every support on every fold, shape (supports, folds).

    For a nested path (each support one column more than the last) one QR per
    fold serves every prefix: the coefficients of the first p columns solve the
    leading p x p block of R. Otherwise each support is refitted.
    """
    from scipy.linalg import solve_triangular

    errors = np.empty((len(supports), len(folds)))
    order = _nested_order(supports)
    if order is not None and order:
        sizes = [len(s) for s in supports]
        for f, (train, test) in enumerate(folds):
            Q, R = np.linalg.qr(A[train][:, order])
            qb = Q.T @ b[train]
            At, bt = A[test][:, order], b[test]
            diag = np.abs(np.diag(R))
            for i, p in enumerate(sizes):
                if p == 0:
                    errors[i, f] = float(np.mean(bt**2))
                    continue
                if diag[:p].min() <= 1e-10 * max(diag[:p].max(), 1e-300):
                    c, *_ = np.linalg.lstsq(A[train][:, order[:p]], b[train], rcond=None)
                else:
                    c = solve_triangular(R[:p, :p], qb[:p])
                errors[i, f] = float(np.mean((bt - At[:, :p] @ c) ** 2))
        return errors
    for i, s in enumerate(supports):
        for f, (train, test) in enumerate(folds):
            if s:
                c, *_ = np.linalg.lstsq(A[train][:, s], b[train], rcond=None)
                r = b[test] - A[test][:, s] @ c
            else:
                r = b[test]
            errors[i, f] = float(np.mean(r**2))
    return errors


def choose_support(supports: Sequence[Sequence[int]], A: np.ndarray, b: np.ndarray, rule: str,
                   segments: np.ndarray | None = None, n_folds: int = N_FOLDS,
                   inputs: np.ndarray | None = None) -> tuple[int, list[dict]]:
    """Index of the support a size rule keeps, and one row per support (``n_terms rss score``).

    ``A``, ``b``: the (weighted, standardized) columns and target the supports
    index. Supports are weighed in the order given; ties go to the smaller one.
    ``inputs``: with the ``cv`` rule, the rows' raw input signals; given, the
    folds are :func:`interpolation_folds` instead of contiguous blocks.
    """
    if rule not in SIZE_RULES:
        raise ValueError(f"size rule {rule!r}: choose one of {', '.join(SIZE_RULES)}")
    supports = [list(s) for s in supports]
    if not supports:
        raise ValueError("choose_support: no candidate support")
    n = b.size
    rss = np.array([_rss(A, b, s) for s in supports])
    floor = 1e-14 * float(b @ b) + 1e-300
    sizes = np.array([len(s) for s in supports])
    biggest = supports[int(np.argmax(sizes))]
    coef, *_ = np.linalg.lstsq(A[:, biggest], b, rcond=None) if biggest else (np.zeros(0),)
    residual = b - (A[:, biggest] @ coef if biggest else 0.0)
    spread = np.full(len(supports), np.nan)
    if rule in ("bic", "aic"):
        score = n * np.log(np.maximum(rss, floor) / n) + (np.log(n) if rule == "bic" else 2.0) * sizes
    elif rule == "bic_ess":
        n_eff = effective_sample_size(residual, segments)
        score = n_eff * np.log(np.maximum(rss, floor) / n) + np.log(n_eff) * sizes
    else:
        folds = cv_folds(n, segments, residual, n_folds) if inputs is None else \
            interpolation_folds(n, segments, residual, inputs, n_folds)
        errors = _cv_errors(supports, A, b, folds)
        score = errors.mean(axis=1)
        spread = errors.std(axis=1, ddof=1) / np.sqrt(len(folds)) if len(folds) > 1 else np.zeros(len(supports))
    order = np.lexsort((sizes, score))
    best = int(order[0])
    chosen = best
    if rule == "cv":  # one-standard-error rule: the smallest support within one SE of the best
        within = np.flatnonzero(score <= score[best] + spread[best])
        chosen = int(within[np.lexsort((score[within], sizes[within]))[0]])
    rows = [{"n_terms": int(sizes[i]), "rss": float(rss[i]), "score": float(score[i]),
             "score_se": float(spread[i]), "chosen": i == chosen} for i in range(len(supports))]
    return chosen, rows


class PathScreen(Screen):
    """A screen that proposes a path of supports and lets the shared size rule pick one.

    Subclasses implement :meth:`path` on the standardized, weighted columns.
    The constant (when kept) is in every support and is not penalized.

    Parameters
    ----------
    rule : {"bic", "aic", "bic_ess", "cv"}
        The size rule (module docstring).
    max_terms : int or None
        A cap applied after the size rule: when the rule chooses a larger
        support, it chooses again among those of at most this many terms
        (None: no cap). A cap at or above the chosen size changes nothing.
    keep_constant : bool
        The constant ``1`` is in every support.
    """

    #: how the ``cv`` rule holds out samples: ``blocked`` (contiguous blocks) or ``interpolate``
    #: (:func:`interpolation_folds`, for a single training trial; module docstring)
    held_out = "blocked"

    def __init__(self, rule: str = "cv", max_terms: int | None = None, keep_constant: bool = True) -> None:
        if rule not in SIZE_RULES:
            raise ValueError(f"rule {rule!r}: choose one of {', '.join(SIZE_RULES)}")
        self.rule = rule
        self.max_terms = check_max_terms(max_terms)
        self.keep_constant = bool(keep_constant)

    @abstractmethod
    def path(self, A: np.ndarray, b: np.ndarray, const: int | None, limit: int) -> list[list[int]]:
        """Candidate supports (column indices of ``A``, the constant excluded), at most ``limit`` terms each."""

    def fit(self, terms, X, y, weights=None, segments=None):
        from .library import Standardizer

        terms = list(terms)
        X = np.asarray(X, dtype=float)
        y = np.asarray(y, dtype=float)
        n, m = X.shape
        w = as_weights(weights, n)
        sw = np.sqrt(w)
        const = terms.index("1") if "1" in terms and self.keep_constant else None
        A = Standardizer.fit(terms, X, w).transform(X) * sw[:, None]
        b = y * sw
        forced = [const] if const is not None else []
        # at most one coefficient per ten samples: beyond that no rule can judge a support
        limit = min(m, n // 10) - len(forced)
        raw = self.path(A, b, const, max(limit, 0))
        supports, seen = [list(forced)], {tuple(forced)}
        for s in raw:
            full = sorted(set(forced) | {int(j) for j in s})
            if len(full) - len(forced) <= limit and tuple(full) not in seen:
                seen.add(tuple(full))
                supports.append(full)
        inputs = None
        if self.held_out == "interpolate":  # the first-degree terms are the signals themselves
            inputs = X[:, [j for j, t in enumerate(terms) if t != "1" and not any(c in t for c in "*^")]]
        chosen, rows = choose_support(supports, A, b, self.rule, segments, inputs=inputs)
        # the cap is a safety limit applied after the rule, not part of it: a cap at or above the size the
        # data chose changes nothing; a smaller one makes the rule choose again among the supports it allows
        if self.max_terms is not None and len(supports[chosen]) > self.max_terms:
            allowed = [i for i, s in enumerate(supports) if len(s) <= self.max_terms]
            pick, _ = choose_support([supports[i] for i in allowed], A, b, self.rule, segments, inputs=inputs)
            chosen = allowed[pick]
            for i, row in enumerate(rows):
                row["chosen"] = i == chosen
        self.path_ = [{**row, "terms": " ".join(terms[j] for j in s)} for row, s in zip(rows, supports)]
        self.history_ = [{"step": i, "move": "support", "term": row["terms"], "n_terms": row["n_terms"],
                          "rss": row["rss"], self.rule: row["score"]} for i, row in enumerate(self.path_)]
        best = supports[chosen] or [int(np.argmax(np.einsum("ij,ij->j", X, X)))]
        return self._finish(terms, X, y, w, best)


def reduced_system(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """An m-row system with the least-squares solutions of ``(A, b)`` (``R`` and ``Q'b`` of A's QR).

    Any estimator whose objective is ``|A c - b|^2`` plus a penalty on ``c``
    (ridge, L0, L1) has the same minimizers on it; solvers that work row by row
    then cost m instead of n rows.
    """
    Q, R = np.linalg.qr(A)
    return R, Q.T @ b


def run_screen(samples, terms: Sequence[str], method: str, options, keep_constant: bool, over=None, prepare=None,
               se=None):
    """Eq. 5.1 on screened samples: the library's values, aliases removed, fitted by the screen ``method``.

    Parameters
    ----------
    samples : humanjoint.laws.samples.Samples
        The screened rows (their weights and runs go to the screen).
    terms : sequence of str
        The candidate library.
    method : str
        A screen of :data:`humanjoint.laws.methods.SCREENS`, with ``options`` its settings
        (``keep_constant`` added unless they name it).
    over : humanjoint.terms.SignalSet, optional
        The signals of ``samples.z`` (default the NMM's).
    prepare : callable, optional
        Applied to the screen before it is fitted, returning it (how its ``cv`` rule holds out samples:
        :func:`humanjoint.laws.decisions.held_out_by_training`).
    se : humanjoint.laws.uncertainty.StandardErrors, optional
        Replaces the screen's ``stderr_`` by this method's, over the runs of
        ``samples`` (the OLS ones stay as ``stderr_iid_``); None: the OLS ones.

    Returns
    -------
    (Screen, list of str, dict)
        The fitted screen, the candidates it weighed, the aliases left out (term -> the kept one).
    """
    from .library import design, drop_aliases
    from .methods import make_screen

    X = design(terms, samples.z) if over is None else design(terms, samples.z, over)
    kept, X_kept, aliases = drop_aliases(list(terms), X)
    settings = {"keep_constant": keep_constant, **dict(options or {})}
    screen = make_screen(method, **settings)
    if prepare is not None:
        screen = prepare(screen)
    fitted = screen.fit(kept, X_kept, samples.y, samples.weights, samples.segments)
    fitted.stderr_iid_ = np.asarray(fitted.stderr_, dtype=float)
    fitted.se_method_ = "iid"
    if se is not None and len(fitted.terms_) and np.all(np.isfinite(fitted.stderr_)):
        cols = [kept.index(t) for t in fitted.terms_]
        fitted.stderr_ = se.linear(X_kept[:, cols], samples.y, fitted.coef_, samples.weights, samples.segments)
        fitted.se_method_ = se.name
    return fitted, kept, aliases
