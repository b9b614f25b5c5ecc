"""The coverage of the position ``full`` band under each band rule, on synthetic trials whose k(t) is known.

``python -m humanjoint.benchmark.band_coverage RESULTS_DIR [auto|constant] [measured|measured_degree]`` (the
constant fit's background, the profiles' noise source) prints, per trial, the `full` profile's
corr, RMS error over the truth's SD, bias and, for each rule of :data:`humanjoint.profiles.base.BAND_RULES`,
the band's coverage of the true k on every sample after the first second and its median half-width
(docs/methods/position.md, "The band"). The trials: the default cohort's synthetic position subjects as
``RESULTS_DIR`` holds them (``trials/``, ``constant/`` for whether the build held the reflex pathway,
``synthetic/`` for the truth), and rig-generator trials (:mod:`humanjoint.synth.position_rig`) of every kind
on :data:`RIG_SEEDS`. One λ per trial and inertia setting (the discrepancy principle's), both bands from it;
each trial twice, its I held at the constant fit and refitted by the whole-trial window (:data:`REFIT_HELD`;
``I_refit``, and ``I`` the value the profile used), and the default band's coverage split where the
operating angle moves between holds and where it holds (``cov_moving``, ``cov_still``).
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

#: The rig trials' seeds (each kind), and their length [s].
RIG_SEEDS, RIG_DURATION_S = tuple(range(3, 9)), 20.0
#: The whole-trial window's inertia: held at the constant fit, refitted with k(t) (the default).
REFIT_HELD = (False, True)
#: The operating angle's speed [rad/s] above which a sample counts as between holds (``cov_moving``).
MOVING_RAD_S = 1e-3
#: The synthetic position subjects of the default cohort.
COHORT = ("A1", "A2", "A3", "A4", "A5", "A6")


def _items(results: Path, background: str):
    from ..io.position import PositionSettings, to_position_grid
    from ..io.raw import RawTrial
    from ..io.trial import Trial
    from ..paradigms.impedance.constants import fit_constants
    from ..paradigms.impedance.reflex import ReflexSpec
    from ..synth.position_rig import KINDS, RigTruth, generate_rig_trial, truth_on_grid
    from ..workflow.truth import truth_trial

    for subject in COHORT:
        paths = sorted((results / "trials" / subject / "position").glob("trial*.parquet"))
        if not paths:
            continue
        trials = [Trial.load(p) for p in paths]
        table = pd.read_csv(results / "constant" / f"{subject}.csv")
        held = table[table.task == "position"].set_index("trial").reflex.astype(bool)  # the build's, per trial
        fit = fit_constants(trials, reflex=[ReflexSpec() if held.get(t.number, False) else None for t in trials],
                            background=background)
        for trial, values, pathway in zip(trials, fit.values, fit.reflex):
            truth = truth_trial(results / "synthetic" / subject, "position", trial.number).k.to_numpy()[: trial.n]
            yield "cohort", trial, values, pathway, truth
    for kind in KINDS:
        for seed in RIG_SEEDS:
            rig = RigTruth(kind=kind, duration_s=RIG_DURATION_S)
            raw, ground = generate_rig_trial(rig, seed)
            rec = RawTrial("rig.csv", "position", raw.time_s.to_numpy(), raw.theta_rad.to_numpy(),
                           raw.torque_nm.to_numpy(), np.zeros(len(raw)), rig.rate_hz, has_target=False)
            trial = Trial.from_frame(to_position_grid(rec, PositionSettings()),
                                     {"subject": f"rig-{kind}", "task": "position", "trial": seed})
            yield ("rig", trial, fit_constants([trial], background=background).values[0], None,
                   truth_on_grid(ground, trial.dt, trial.n).k.to_numpy())


def _split_coverage(trial, profile, k_true: np.ndarray, skip_s: float) -> dict:
    """The band's coverage of the truth where the operating angle moves (``cov_moving``, |dθ_op/dt| above
    :data:`MOVING_RAD_S`) and where it holds (``cov_still``), after ``skip_s`` [s]; NaN where there is none."""
    late = np.asarray(trial.t) >= skip_s
    moving = np.abs(np.gradient(np.asarray(trial.target, dtype=float), trial.dt)) > MOVING_RAD_S
    inside = (np.asarray(profile.k_lo) <= k_true) & (k_true <= np.asarray(profile.k_hi))
    return {f"cov_{name}": float(inside[late & part].mean()) if (late & part).any() else float("nan")
            for name, part in (("moving", moving), ("still", ~moving))}


def band_coverage(results, background: str = "auto", skip_s: float = 1.0, noise: str = "measured") -> pd.DataFrame:
    """One row per trial: ``set subject trial I corr rms_sd bias f cov_{rule} half_{rule}`` (module docstring).

    The scores are :func:`humanjoint.profiles.report.recovery`'s on every sample after ``skip_s`` [s], as the
    recovery targets score them: ``corr``, ``rmse_rel`` (as ``rms_sd``), ``bias``, ``coverage`` and
    ``band_halfwidth`` (a truth with no spread gets its RMS error over a 1e-12 N m/rad floor).
    """
    from ..paradigms.impedance.paradigm import ImpedanceParadigm
    from ..profiles.base import BAND_RULES
    from ..profiles.methods import make_method
    from ..profiles.regularization import Discrepancy
    from ..profiles.report import recovery

    paradigm, full, rows = ImpedanceParadigm(), make_method("full", {}), []
    for label, trial, values, pathway, k_true in _items(Path(results), background):
        truth = pd.DataFrame({"k": k_true})
        for refit in REFIT_HELD:
            problem = paradigm.profile_problem(trial, values, reflex=pathway, refit_held=refit)
            smoothing = Discrepancy(noise=noise).choose(problem, full)
            row = {"set": label, "subject": trial.subject, "trial": trial.number, "I_refit": refit, "I": values["I"]}
            for rule in BAND_RULES:
                profile = problem.fit(full, replace(smoothing, band=rule))
                meta = {"subject": trial.subject, "trial": trial.number, "method": "full", "status": profile.status}
                scores = recovery(paradigm.profile_frame(profile, trial), meta, truth, 0.0, skip_s, column="k")
                row.update({"corr": scores["corr"], "rms_sd": scores["rmse_rel"], "bias": scores["bias"]})
                if "band_factor" in profile.noise:
                    row["f"] = profile.noise["band_factor"]
                row[f"cov_{rule}"] = scores["coverage"]
                row[f"half_{rule}"] = scores["band_halfwidth"]
                if rule == "long_run":
                    row.update(_split_coverage(trial, profile, k_true, skip_s))
            if refit:
                row["I"] = profile.extras["held"]["I"]
            rows.append(row)
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    from ..profiles.base import BAND_RULES

    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        raise SystemExit("usage: python -m humanjoint.benchmark.band_coverage RESULTS_DIR [auto|constant] "
                         "[measured|measured_degree]")
    table = band_coverage(argv[0], argv[1] if len(argv) > 1 else "auto",
                          noise=argv[2] if len(argv) > 2 else "measured")
    with pd.option_context("display.width", 250, "display.max_rows", 500):
        # fixed decimals: a rig-constant trial's rms_sd (over the 1e-12 floor) would turn the column to exponents
        print(table.to_string(index=False, float_format="{:.3f}".format))
    for (label, refit), part in table.groupby(["set", "I_refit"]):
        for rule in BAND_RULES:
            c = part[f"cov_{rule}"]
            print(f"{label} I {'refitted' if refit else 'held'} {rule}: {int(((c >= 0.90) & (c <= 0.98)).sum())} of "
                  f"{len(c)} in [0.90, 0.98]; median {c.median():.3f} (range {c.min():.3f}-{c.max():.3f}); "
                  f"median rms_sd {part.rms_sd.median():.3f}")


if __name__ == "__main__":
    main()
