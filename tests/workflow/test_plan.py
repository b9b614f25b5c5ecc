"""The plan of a configuration: which results it builds, from which inputs (humanjoint/workflow/plan/)."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import yaml

from humanjoint.workflow import plan

REPO = Path(__file__).resolve().parents[2]
SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


def default_plan() -> plan.Plan:
    return plan.load(yaml.safe_load((REPO / "config" / "config.yaml").read_text()), SCHEMA)


def test_the_default_cohort_builds_every_stage():
    p = default_plan()
    outputs = p.all_outputs()
    trials = [f for f in outputs if f.startswith("results/trials/")]
    # 12 subjects with 6 step trials, S1 and S2 with 10 disturbance trials, the synthetic ankles A1, A2 with 3 + 2
    # position trials, A3 (cycles), A4 (a contraction ramp), A5 (a late reflex), A6 (a sweep) with 2 each
    assert len(trials) == 12 * 6 + 2 * 10 + 3 + 2 + 4 * 2
    position = [f for f in outputs if "/position/" in f and f.startswith("results/profiles/")]
    assert len([f for f in position if f.endswith(".parquet")]) == (5 + 4 * 2) * 2  # two methods
    assert sorted(f for f in position if f.endswith(".phase.csv")) == [
        "results/profiles/A3/position/trial01.phase.csv", "results/profiles/A3/position/trial02.phase.csv"]
    assert len([f for f in outputs if f.startswith("results/profiles/S")]) == 2 * 10 * 2  # two methods
    assert "results/profiles/recovery.csv" in outputs  # S1 and S2 are synthetic
    # the recovery targets: the full profile of every synthetic trial of both paradigms, one table
    assert "results/tables/recovery_targets.csv" in outputs
    targets = p.recovery_targets_inputs(SimpleNamespace())
    assert len(targets["disturbance"]) == 2 * 10 and len(targets["position"]) == 5 + 4 * 2
    assert all(f.endswith(".full.parquet") for f in targets["disturbance"] + targets["position"])
    assert [d.rsplit("/", 1)[1] for d in targets["truth"]] == ["S1", "S2", "A1", "A2", "A3", "A4", "A5", "A6"]
    assert list(p.law_figures()) == ["fig5_2", "fig5_3", "fig5_4", "fig5_5", "fig5_6"]
    assert p.recovery_models == ["model1", "model2", "combined"]
    assert {"results/figures/fig6_4.png", "results/validation/mixed_effects.csv"} <= set(outputs)
    assert len(outputs) == len(set(outputs))


def test_input_functions_name_the_files_of_a_job():
    p = default_plan()
    inputs = p.model_train_inputs(SimpleNamespace(model="combined"))
    assert inputs["trials"] == ["results/trials/S2/disturbance/trial01.parquet",
                                "results/trials/S2/disturbance/trial02.parquet"]
    assert inputs["profiles"] == ["results/profiles/S2/trial01.full.parquet", "results/profiles/S2/trial02.full.parquet"]
    fig = p.law_figure_inputs("combined", "other")(SimpleNamespace())
    assert fig["trials"] == ["results/trials/S1/disturbance/trial01.parquet"] and fig["nmm"] == [
        "results/constant/S1_nmm.json"]
    assert p.profile_params()["constraints"]["interval_steps"] == 50


def test_a_real_subject_without_models_builds_no_law(tmp_path):
    raw = tmp_path / "P1" / "step"
    raw.mkdir(parents=True)
    (raw / "trial01.csv").write_text("time_s,theta_rad,torque_nm,target_rad\n")
    p = plan.load({"subjects": {"P1": {"raw_dir": str(tmp_path / "P1"), "height_m": 1.7, "mass_kg": 70}}}, SCHEMA)
    outputs = p.all_outputs()
    assert "results/trials/P1/step/trial01.parquet" in outputs
    assert not p.models and not p.law_figures() and not p.bench_outputs()
    assert not [f for f in outputs if "/models/" in f or "/validation/" in f or "/profiles/" in f]
    assert p.ingest_input(SimpleNamespace(subject="P1", task="step", nn="01")).endswith("P1/step/trial01.csv")


def test_the_robustness_and_comparison_targets_are_planned_apart_from_the_default_build():
    p = default_plan()
    outputs = p.all_outputs()
    assert not any(f.startswith("results/laws/") for f in outputs)  # rule all does not pay for them
    assert p.comparison_models() == ["model1", "model2", "combined"]  # each trained on one synthetic subject
    files = p.comparison_inputs(SimpleNamespace())
    assert files["model1__other"] == [f"results/trials/S2/disturbance/trial{n:02d}.parquet" for n in range(2, 11)]
    assert files["model1__steps"] == [f"results/trials/S2/step/trial{n:02d}.parquet" for n in range(1, 7)]
    assert files["combined__truth"] == ["results/synthetic/S2"]
    assert set(p.robustness_inputs(SimpleNamespace())) >= {"model2__trials", "model2__profiles", "model2__other"}
    # their settings are not the law stage's: changing them re-runs no model
    assert set(p.law_settings()) == set(p.config["laws"]) - {"robustness", "comparison"}
    assert p.model_train_inputs(SimpleNamespace(model="model1"))["steps"] == files["model1__steps"]


def test_a_cohort_of_measured_position_trials_alone_plans_no_recovery():
    raw = (REPO / "../shared/realdata/reklab_ankle_stationary").resolve()
    if not raw.is_dir():
        import pytest

        pytest.skip("the shared real recordings are not beside the repository")
    config = yaml.safe_load((REPO / "config/examples/reklab_ankle.yaml").read_text())
    config["subjects"]["RK1"]["raw_dir"] = str(raw / "original")
    p = plan.load(config, SCHEMA)
    assert [d["path"] for d in p.downloads()] == [str(raw / "original" / "experimental_data.mat")]
    outputs = p.all_outputs()
    assert p.synthetic == [] and p.synthetic_position_refs() == [] and p.recovery_targets_outputs() == []
    assert not [f for f in outputs if "recovery" in f or f.startswith("results/synthetic")]
    assert "results/tables/position_trials.csv" in outputs and "results/validation/position/reklab_ankle.csv" in outputs
    assert len([f for f in outputs if f.startswith("results/figures/position/RK1_")]) == 5


def test_the_comparison_weighs_only_named_models_it_can_score():
    """A position model or one without a synthetic subject, named in laws.comparison.models, is left out."""
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["laws"]["comparison"] = {"models": ["ankle_synthetic", "model1", "no_such_model"]}
    p = plan.load(config, SCHEMA)
    assert "ankle_synthetic" in p.models and p.comparison_models() == ["model1"]


def test_the_law_clock_re_runs_exactly_the_jobs_that_simulate():
    """analysis.law_clock enters the code param of a rule whose script imports the simulator, not of others."""
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    substep = plan.load(config, SCHEMA)
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    config["analysis"]["law_clock"] = "hold"
    hold = plan.load(config, SCHEMA)
    assert substep.config["analysis"]["law_clock"] == "substep"
    assert substep.code("law_model.py") != hold.code("law_model.py")
    assert substep.code("ingest_subject.py") == hold.code("ingest_subject.py")
