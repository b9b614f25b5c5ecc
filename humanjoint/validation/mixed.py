"""Which terms of a law are general and which subject-specific (thesis Sections 7.1, 7.3).

A linear mixed model of the optimized stiffness on a law's terms::

    k(i) = sum_j (beta_j + beta_j,s + b_j,trial) phi_j(z(i-1)) + e(i)

with a fixed effect per term (``beta_j``), a fixed per-subject shift of every
term's coefficient (``beta_j,s``, the subject-specific part, zero for the
reference subject), and random slopes by trial (``b_j,trial``, diagonal
covariance: how much a term's coefficient wanders from trial to trial within
a subject). A term is *subject-specific* when its between-subject shift is
both significant against the trial-to-trial scatter (Wald z of the shift) and
relevant: the subjects' coefficients differ by more than ``relevance`` of the
larger magnitude, the same margin the ground truth's verdict uses
(:func:`compare_with_truth`). It is *general* otherwise. With thousands of
samples any shift a misspecified term set leaves (a missing term landing on the
constant) is significant, so significance alone answers "do they differ at
all", not "do they differ by more than the margin"; :func:`relevance_sensitivity`
shows the verdicts at other margins. With a single subject, only the
trial-level variances are reported. statsmodels ``MixedLM`` (REML).

The samples are those the profile fits can see (|theta| at least a threshold)
after the early transient, thinned to one every ``stride`` steps so that the
autocorrelation of a 50 Hz trial does not masquerade as evidence.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..io.trial import Trial
from ..nmm.law import SIGNALS, design_matrix, parse_term

#: Default relevance margin of a verdict: the subjects' coefficients of a term differ by more than this
#: fraction of the larger magnitude (config ``validation.mixed_relevance``).
RELEVANCE = 0.25
SPECIFIC, GENERAL = "subject-specific", "general"


def _signals(trial: Trial) -> np.ndarray:
    return np.column_stack([trial.theta, trial.omega, trial.alpha, trial.D, trial.dD, trial.ddD,
                            trial.target - trial.theta])


def stack_samples(pairs: Sequence[tuple[Trial, pd.DataFrame]], terms: Sequence[str], *, min_abs_theta: float,
                  t_min: float, stride: int, delay: int = 1, samples: str = "abs_theta") -> pd.DataFrame:
    """Rows (subject, trial, k, term values) of the identifiable, thinned samples of every trial.

    Identifiable: ``|theta(i - delay)| >= min_abs_theta`` [rad] (``samples="abs_theta"``), or where
    the profile's band marks k(i) so (``samples="identifiable"``, its ``identifiable`` column).
    """
    if samples not in ("abs_theta", "identifiable"):
        raise ValueError(f"samples must be abs_theta or identifiable, got {samples!r}")
    exps = np.array([parse_term(t) for t in terms], dtype=np.int64).reshape(-1, len(SIGNALS))
    frames = []
    for trial, profile in pairs:
        k = profile.k.to_numpy()
        z = _signals(trial)
        n = min(len(k), len(z))
        idx = np.arange(delay, n)
        if samples == "identifiable":
            if "identifiable" not in profile:
                raise ValueError(f"{trial.subject} trial {trial.number}: its profile has no identifiable column")
            seen = profile.identifiable.to_numpy(dtype=bool)[idx]
        else:
            seen = np.abs(trial.theta[idx - delay]) >= min_abs_theta
        keep = seen & (trial.t[idx] >= t_min)
        idx = idx[keep][::stride]
        X = design_matrix(z[idx - delay], exps)
        frame = pd.DataFrame(X, columns=list(terms))
        frame.insert(0, "k", k[idx])
        frame.insert(0, "trial", f"{trial.subject}/{trial.number:02d}")
        frame.insert(0, "subject", trial.subject)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)


def relative_spread(coefficients) -> float:
    """Range of a term's coefficients over subjects over their largest magnitude (0 for all-zero)."""
    c = np.asarray(coefficients, dtype=float)
    top = float(np.max(np.abs(c))) if c.size else 0.0
    return float(np.ptp(c) / top) if top > 1e-12 else 0.0


def significant(table: pd.DataFrame, *, alpha: float) -> dict[str, bool]:
    """Per term: whether some subject's shift has |z| beyond the two-sided ``alpha`` quantile (Wald test)."""
    from scipy import stats

    crit = stats.norm.ppf(1 - alpha / 2)
    out = {}
    for term, group in table.groupby("term", sort=False):
        z = np.abs(group.z.to_numpy(dtype=float))
        out[term] = bool(np.any(z[np.isfinite(z)] > crit))
    return out


def verdicts(table: pd.DataFrame, *, alpha: float, relevance: float) -> dict[str, str]:
    """Per term: subject-specific when its shift is :func:`significant` at ``alpha`` *and* the coefficients'
    :func:`relative_spread` exceeds ``relevance``; general otherwise (module docstring)."""
    sig = significant(table, alpha=alpha)
    return {term: SPECIFIC if sig[term] and relative_spread(group.coefficient) > relevance else GENERAL
            for term, group in table.groupby("term", sort=False)}


def mixed_effects(data: pd.DataFrame, terms: Sequence[str], *, alpha: float = 0.01,
                  relevance: float = RELEVANCE) -> pd.DataFrame:
    """Fit the mixed model; one row per (term, subject) with the verdict.

    Columns: ``term subject coefficient stderr shift shift_stderr z trial_sd
    relative_spread verdict converged n_samples n_trials`` — ``coefficient`` is the term's coefficient for
    that subject (SI), ``shift`` its difference from the reference subject's, ``trial_sd`` the SD of the
    term's coefficient between trials, ``relative_spread`` the range of its coefficients over subjects over
    the largest magnitude. The verdict is :func:`verdicts`' at ``alpha`` and ``relevance``.
    """
    from statsmodels.regression.mixed_linear_model import MixedLM, MixedLMParams

    terms = list(terms)
    subjects = sorted(data.subject.unique())
    ref = subjects[0]
    # scale each term to unit SD so that the optimizer sees comparable slopes
    scale = data[terms].std().replace(0, 1.0).to_numpy()
    Xs = data[terms].to_numpy() / scale
    blocks, names = [Xs], list(terms)
    for s in subjects[1:]:
        blocks.append(Xs * (data.subject.to_numpy() == s)[:, None])
        names += [f"{t}|{s}" for t in terms]
    exog = np.hstack(blocks)
    p, q = exog.shape[1], len(terms)
    free = MixedLMParams.from_components(fe_params=np.ones(p), cov_re=np.eye(q))
    model = MixedLM(data.k.to_numpy(), exog, groups=data.trial.to_numpy(), exog_re=Xs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # convergence chatter; the flag below is what counts
        try:
            fit = model.fit(reml=True, free=free, method=["lbfgs", "powell"])
        except np.linalg.LinAlgError:
            # Powell's line search can step onto a singular random-effects covariance
            # after L-BFGS stopped short; L-BFGS's own end point is then the result,
            # and its convergence flag says whether it converged
            fit = model.fit(reml=True, free=free, method="lbfgs")
    fe = np.asarray(fit.fe_params)
    cov = np.asarray(fit.cov_params())[:p, :p]
    trial_sd = np.sqrt(np.clip(np.diag(np.asarray(fit.cov_re)), 0, None)) / scale
    rows = []
    for j, term in enumerate(terms):
        base, base_se = fe[j], np.sqrt(max(cov[j, j], 0.0))
        rows.append({"term": term, "subject": ref, "coefficient": base / scale[j], "stderr": base_se / scale[j],
                     "shift": 0.0, "shift_stderr": 0.0, "z": np.nan, "trial_sd": trial_sd[j]})
        for m, s in enumerate(subjects[1:], start=1):
            i = m * q + j
            shift, shift_se = fe[i], np.sqrt(max(cov[i, i], 0.0))
            var_sum = cov[j, j] + cov[i, i] + 2 * cov[i, j]
            rows.append({"term": term, "subject": s, "coefficient": (base + shift) / scale[j],
                         "stderr": np.sqrt(max(var_sum, 0.0)) / scale[j], "shift": shift / scale[j],
                         "shift_stderr": shift_se / scale[j], "z": shift / shift_se if shift_se > 0 else np.nan,
                         "trial_sd": trial_sd[j]})
    table = pd.DataFrame(rows)
    table["relative_spread"] = table.term.map(table.groupby("term").coefficient.apply(relative_spread))
    if len(subjects) > 1:
        table["verdict"] = table.term.map(verdicts(table, alpha=alpha, relevance=relevance))
    else:
        table["verdict"] = "single subject"
    table["converged"] = bool(fit.converged)
    table["n_samples"] = len(data)
    table["n_trials"] = data.trial.nunique()
    return table


def projected_truth(pairs: Sequence[tuple[Trial, pd.DataFrame]], hidden: dict[str, dict[str, float]],
                    terms: Sequence[str], **samples) -> dict[str, dict[str, float]]:
    """Each subject's hidden law projected onto the mixed model's ``terms``, on the samples the model sees.

    The mixed model can only hold ``terms``; where a subject's hidden law has
    other terms too (S1's θ² and D² beside a model's θ and D), the best it can
    recover are not the hidden coefficients but the least-squares coefficients
    of ``terms`` for the hidden k on the same samples (the pseudo-true values;
    equal to the hidden ones where the law lies within ``terms``). ``samples``
    are :func:`stack_samples`' selection arguments.
    """
    from ..nmm.law import canonical

    out = {}
    for subject, law in hidden.items():
        mine = [(trial, profile) for trial, profile in pairs if trial.subject == subject]
        if not mine:
            continue
        law = {canonical(t): c for t, c in law.items()}
        hidden_terms = list(law)
        k = stack_samples(mine, hidden_terms, **samples)[hidden_terms].to_numpy() @ np.array(list(law.values()))
        X = stack_samples(mine, list(terms), **samples)[list(terms)].to_numpy()
        coef = np.linalg.lstsq(X, k, rcond=None)[0]
        out[subject] = dict(zip(terms, coef.tolist()))
    return out


def compare_with_truth(table: pd.DataFrame, hidden: dict[str, dict[str, float]], *, rel_tol: float = RELEVANCE,
                       projected: dict[str, dict[str, float]] | None = None) -> pd.DataFrame:
    """Add the hidden laws' coefficients and the ground-truth verdict per term.

    ``hidden`` maps subject -> {term: SI coefficient}. A term is truly
    subject-specific when its true coefficients differ between subjects by
    more than ``rel_tol`` of the larger magnitude (a term absent from a law has
    coefficient 0 there). The true coefficients are ``projected``'s
    (:func:`projected_truth`, column ``projected_coefficient``) where given,
    else the hidden laws' own (``true_coefficient``, always reported).
    """
    from ..nmm.law import canonical

    hidden = {s: {canonical(t): c for t, c in law.items()} for s, law in hidden.items()}
    out = table.copy()
    out["true_coefficient"] = [hidden.get(s, {}).get(t, 0.0) for s, t in zip(out.subject, out.term)]
    reference = "true_coefficient"
    if projected is not None:
        out["projected_coefficient"] = [projected.get(s, {}).get(t, np.nan) for s, t in zip(out.subject, out.term)]
        reference = "projected_coefficient"
    out["true_verdict"] = out.term.map(_true_verdicts(out, reference, rel_tol))
    out["agrees"] = out.verdict == out.true_verdict
    return out


def _true_verdicts(table: pd.DataFrame, reference: str, rel_tol: float) -> dict[str, str]:
    """Per term: subject-specific when the ``reference`` coefficients' :func:`relative_spread` exceeds ``rel_tol``."""
    return {term: SPECIFIC if relative_spread(group[reference]) > rel_tol else GENERAL
            for term, group in table.groupby("term", sort=False)}


def relevance_sensitivity(table: pd.DataFrame, margins: Sequence[float], *, alpha: float) -> pd.DataFrame:
    """The verdicts of a fitted ``table`` (:func:`mixed_effects`) at each relevance margin, one row per (margin, term).

    Columns ``margin term relative_spread significant verdict`` and, where ``table`` carries the ground truth
    (:func:`compare_with_truth`), ``true_relative_spread true_verdict agrees``, the truth judged at the same
    margin. The fit is the same at every margin; only the question "do the subjects differ by more than
    the margin" changes. With margin 0 the verdict is significance alone.
    """
    if "verdict" in table and (table.verdict == "single subject").all():
        return pd.DataFrame(columns=["margin", "term", "relative_spread", "significant", "verdict"])
    reference = "projected_coefficient" if "projected_coefficient" in table else (
        "true_coefficient" if "true_coefficient" in table else None)
    sig = significant(table, alpha=alpha)
    rows = []
    for margin in margins:
        verdict = verdicts(table, alpha=alpha, relevance=float(margin))
        truth = _true_verdicts(table, reference, float(margin)) if reference else {}
        for term, group in table.groupby("term", sort=False):
            row = {"margin": float(margin), "term": term, "relative_spread": relative_spread(group.coefficient),
                   "significant": sig[term], "verdict": verdict[term]}
            if reference:
                row.update(true_relative_spread=relative_spread(group[reference]), true_verdict=truth[term],
                           agrees=verdict[term] == truth[term])
            rows.append(row)
    return pd.DataFrame(rows)
