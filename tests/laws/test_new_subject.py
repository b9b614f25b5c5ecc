"""A subject added by config with a hidden law the project never saw
(config/examples/new_subject.yaml); a model trained on three of its trials finds the law's
dominant term and improves the SSE on its other trials by at least half (median).

Slow (about 2 minutes on 2 cores): it builds the subject from raw data in a scratch directory.
Run with ``pytest -m slow tests/laws/test_new_subject.py``.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from humanjoint.io.trial import Trial
from humanjoint.laws.library import design, trial_signals
from humanjoint.nmm import StiffnessLaw

REPO = Path(__file__).resolve().parents[2]
EXAMPLE = REPO / "config" / "examples" / "new_subject.yaml"


def term_contributions(law: StiffnessLaw, trials) -> dict[str, float]:
    """How much each term moves k: |coefficient| x standard deviation of the term over the trials [N m/rad]."""
    X = design(law.terms, np.vstack([trial_signals(t) for t in trials]))
    return {t: abs(c) * float(X[:, j].std()) for j, (t, c) in enumerate(zip(law.terms, law.coefficients))}


@pytest.mark.slow
def test_a_new_subject_s_law_is_found_and_predicts_its_other_trials(tmp_path):
    example = yaml.safe_load(EXAMPLE.read_text())
    (subject, entry), = example["subjects"].items()
    (model, spec), = example["models"].items()
    # the settings of `--configfile config/config.yaml config/examples/new_subject.yaml`, with the new
    # subject and model alone (the default cohort's figure and sweep choices removed with it)
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for key in ("sensitivity", "figures"):
        config.pop(key)
    config["laws"].pop("other_subject_trial")
    config["laws"]["thesis_models"] = {}
    config.update(subjects=example["subjects"], models=example["models"])
    config["profiles"]["methods"] = ["full"]  # the law screens the whole-trial profile only
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "config.yaml").write_text(yaml.safe_dump(config))
    run = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(tmp_path),
                          "--cores", "2", f"results/models/{model}/recovery.csv"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr[-3000:]

    performance = pd.read_csv(tmp_path / f"results/models/{model}/performance.csv")
    train = {int(ref["trial"]) for ref in spec["train"]}
    assert set(performance[performance.train].trial) == train and len(train) == 3
    other = performance[~performance.train]
    assert len(other) == entry["synthetic"]["trials"]["disturbance"] - 3 and (other.status == "ok").all()
    print("improvement on the training trials:", performance[performance.train].improvement.round(3).tolist(),
          "on the other trials:", other.improvement.round(3).tolist())
    assert other.improvement.median() >= 0.5

    hidden = StiffnessLaw.from_dict(entry["synthetic"]["law"])
    trials = [Trial.load(p) for p in sorted((tmp_path / f"results/trials/{subject}/disturbance").glob("trial*.parquet"))]
    contribution = term_contributions(hidden, trials)
    dominant = max((t for t in contribution if t != "1"), key=contribution.get)
    recovery = pd.read_csv(tmp_path / f"results/models/{model}/recovery.csv")
    found = set(recovery[recovery.role == "found"].term)
    print("hidden terms by contribution [N m/rad]:", {t: round(v, 3) for t, v in contribution.items()},
          "found:", sorted(found), "missed:", sorted(set(recovery[recovery.role == "missed"].term)),
          "extra:", sorted(set(recovery[recovery.role == "extra"].term)),
          "hidden law's own improvement on the other trials:", round(float(recovery.hidden_improvement_other.iloc[0]), 3))
    fitted = json.loads((tmp_path / f"results/constant/{subject}_nmm.json").read_text())
    print("fitted constants:", {k: round(fitted[k], 3) for k in ("K0", "B0", "G")},
          "truth:", {k: entry["synthetic"]["nmm"].get(k) for k in ("K0", "B0", "G")})
    assert {"1", dominant} <= found
