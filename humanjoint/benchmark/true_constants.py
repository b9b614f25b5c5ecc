"""How much of a disturbance profile's error the subject's NMM constants cause: fitted against true constants.

``python -m humanjoint.benchmark.true_constants RESULTS_DIR SUBJECT [TRIALS|all] [subject|trial]`` fits the
``full`` k(t) of
each named disturbance trial (default: all of the subject's) of a synthetic subject twice, with the constants
the build fitted (``constant/{SUBJECT}_nmm.json``) and with the constants its ground truth was generated
from (``synthetic/{SUBJECT}/truth/subject.json``), the profile settings of ``config/config.yaml``, and
prints the recovery-target scores of both (:func:`humanjoint.profiles.targets.target_row`: correlation,
RMS error over the truth's spread, band coverage), the unknown torque's SD and the profiles' REML criterion
(summed per constant set: the likelier controller has the lower), and the fitted constants beside the true
ones; the last argument overrides ``reml``'s ``torque`` (whose torque noise). Where the
true constants do not improve the scores, the profile's error is not the constants' (docs/methods/chapter4.md,
"The band, and where k is identifiable"). It reads the ground truth, so it is a check, never a fitting stage.
"""

from __future__ import annotations

import json
import logging
import sys
import tempfile
from pathlib import Path

import pandas as pd

#: The NMM constants compared (the ones the step fit may move).
COMPARED = ("K0", "B0", "G", "tau_p", "tau_v", "w_p", "Kp", "Ki")


def _profile_settings(config_path: Path) -> dict:
    import yaml

    from ..workflow import plan as hj_plan

    config = yaml.safe_load(config_path.read_text())
    schema = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
    plan = hj_plan.load(config, schema)
    return plan.profile_params(), dict(config["profiles"]["recovery_targets"])


def compare(results, subject: str, trials=None, config_path=None, torque: str | None = None
            ) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(scores, constants): one row per trial and constant set; the fitted and the true constants.

    The profiles are fitted as the profile stage fits them: with ``reml``'s ``torque: subject``,
    the unknown torque's SD held at the median of the named trials' own estimates under each constant set;
    ``torque`` (``subject`` or ``trial``) overrides the config's.
    """
    from ..profiles.constraints import ProfileConstraints
    from ..profiles.report import profile_frame
    from ..profiles.targets import Targets, target_row
    from ..workflow.stages.profiles import fit_trial_profile, subject_settings
    from ..workflow.truth import truth_trial

    results = Path(results)
    config_path = Path(config_path) if config_path else Path(__file__).resolve().parents[2] / "config" / "config.yaml"
    settings, targets = _profile_settings(config_path)
    targets = Targets(**targets)
    truth_dir = results / "synthetic" / subject
    true_nmm = json.loads((truth_dir / "truth" / "subject.json").read_text())["nmm"]
    fitted_json = results / "constant" / f"{subject}_nmm.json"
    fitted = json.loads(fitted_json.read_text())
    paths = sorted((results / "trials" / subject / "disturbance").glob("trial*.parquet"))
    if trials:
        paths = [p for p in paths if int(p.stem.removeprefix("trial")) in set(trials)]
    if not paths:
        raise SystemExit(f"{results / 'trials' / subject / 'disturbance'}: no disturbance trials {trials or ''}")
    rows = []
    with tempfile.TemporaryDirectory() as scratch:
        true_json = Path(scratch) / f"{subject}_true.json"
        true_json.write_text(json.dumps(true_nmm))
        for label, nmm in (("fitted", fitted_json), ("true", true_json)):
            reg = dict(settings["regularization_settings"] or {})
            if torque is not None:
                reg["torque"] = torque
            # as the profile stage: the subject's torque noise where torque: subject asks for it
            reg = subject_settings(paths, nmm, results / "constant" / f"{subject}.csv",
                                   ProfileConstraints(**settings["constraints"]), settings,
                                   logging.getLogger(__name__), reg)
            for path in paths:
                result, row, trial = fit_trial_profile(
                    path, nmm, results / "constant" / f"{subject}.csv", "full",
                    ProfileConstraints(**settings["constraints"]), settings["solver"], settings["analysis_steps"],
                    settings["regularization"], reg)
                meta = {"subject": subject, "trial": trial.number, "method": "full", "status": row["status"]}
                scores = target_row("disturbance", profile_frame(result, trial, settings["min_abs_theta"]), meta,
                                    truth_trial(truth_dir, "disturbance", trial.number), targets)
                rows.append({"constants": label, "trial": trial.number, "status": row["status"],
                             "sigma_w": row["sigma_w"],
                             "criterion": float((result.noise or {}).get("reml_criterion", float("nan"))),
                             **{k: scores[k] for k in ("corr", "rms_over_sd", "coverage")}})
    constants = pd.DataFrame({"fitted": {k: fitted.get(k) for k in COMPARED},
                              "true": {k: true_nmm.get(k) for k in COMPARED}})
    return pd.DataFrame(rows), constants


def main(argv=None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) < 2:
        raise SystemExit("usage: python -m humanjoint.benchmark.true_constants RESULTS_DIR SUBJECT [1,5,7|all] "
                         "[subject|trial]")
    trials = [int(x) for x in argv[2].split(",")] if len(argv) > 2 and argv[2] != "all" else None
    scores, constants = compare(argv[0], argv[1], trials, torque=argv[3] if len(argv) > 3 else None)
    with pd.option_context("display.width", 200):
        print(constants.T.to_string(float_format="{:.4g}".format))
        print(scores.pivot(index="trial", columns="constants", values=["corr", "rms_over_sd", "coverage", "sigma_w", "criterion"])
              .to_string(float_format="{:.3f}".format))
        # the profiles' REML criterion (-2 log restricted likelihood) summed: lower is the likelier controller
        print(scores.groupby("constants").criterion.sum().to_string(float_format="{:.1f}".format))


if __name__ == "__main__":
    main()
