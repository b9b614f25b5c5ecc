# Config validation, look-ups and input functions shared by all rule files.
from pathlib import Path

from humanjoint.registries import registry
from humanjoint.workflow import config as hj
from humanjoint.workflow import provenance


hj.validate_schema(config, workflow.source_path("../schemas/config.schema.yaml"))  # once: short messages, defaults
config["subjects"] = hj.with_clones(config)  # `cohort:` adds virtual subjects (none by default)
hj.check_config(config)

SUBJECTS = config["subjects"]
TRIALS = {name: hj.subject_trials(name, entry) for name, entry in SUBJECTS.items()}
SYNTHETIC = [name for name, entry in SUBJECTS.items() if hj.is_synthetic(entry) and "raw_dir" not in entry]


wildcard_constraints:
    subject=r"[A-Za-z0-9_-]+",
    task="|".join(hj.TASKS),
    nn=r"\d\d",


# ---- resources: the convention every rule follows ---------------------------
# Every rule states what ONE of its jobs needs (measured), never a site detail;
#   threads:  cores the job really uses (1 for the single-threaded numpy/numba code)
#   mem_mb:   ~2-3x the largest max_rss in results/benchmarks/<stage>/*.tsv, rounded up
#   runtime:  minutes, ~5x the slowest benchmark "s" (at least 2 for a job of seconds:
#             start-up on a busy node); a callable when it grows with the trials
# Partition, account and per-job core limits live in workflow/profiles/slurm only.
# Short per-trial rules are batched there with `groups:`/`group-components:`
# (README, "Running on a SLURM cluster"); a new stage measures its jobs with
# `humanjoint benchmark cohort` and results/benchmarks/summary.csv.


# ---- package code: jobs re-run when the humanjoint code their script imports changes ----


def package_code(script):
    """Hash of the package modules workflow/scripts/<script> imports (humanjoint/provenance.py).

    Each rule passes it as the param `code`. Snakemake's own code trigger sees
    only the few lines of the script; its params trigger sees this hash.
    """
    return provenance.code_hash(Path(workflow.basedir) / "workflow" / "scripts" / script)


def synth_runtime(wildcards):
    """Minutes for one synth_subject job: ~0.3-1 s per trial measured, so 2 + 1 per 20 trials."""
    return 2 + sum(len(n) for n in TRIALS[wildcards.subject].values()) // 20


def raw_trial(wildcards):
    """Path of one trial's raw file."""
    entry = SUBJECTS[wildcards.subject]
    return str(hj.raw_trial_path(wildcards.subject, entry, wildcards.task, int(wildcards.nn)))


def ingest_input(wildcards):
    """The raw file of a real trial, or the folder rule synth_subject writes it into."""
    if wildcards.subject in SYNTHETIC:
        return f"{hj.SYNTHETIC_ROOT}/{wildcards.subject}"
    return raw_trial(wildcards)


def trial_metadata(wildcards):
    """Provenance stored in the 50 Hz Parquet: per subject, never the ground truth."""
    entry = SUBJECTS[wildcards.subject]
    return {
        "subject": wildcards.subject,
        "task": wildcards.task,
        "trial": int(wildcards.nn),
        "synthetic": hj.is_synthetic(entry),
        "height_m": entry["height_m"],
        "mass_kg": entry["mass_kg"],
    }


def trial_files(task=None, subjects=None):
    """50 Hz trial Parquet files of the given task (all tasks by default)."""
    files = []
    for name in subjects or SUBJECTS:
        for t, numbers in TRIALS[name].items():
            if task in (None, t):
                files += [f"results/trials/{name}/{t}/trial{n:02d}.parquet" for n in numbers]
    return files


# ---- Chapter 3: constant fits (rules in constant.smk) ------------------------


def subject_trial_files(wildcards):
    """All 50 Hz trials of one subject (step trials feed its constants, every trial gets a K)."""
    return trial_files(subjects=[wildcards.subject])


def subject_start(wildcards):
    """Where the subject-constant fit starts: MODEL.md defaults at the subject's size (never its ground truth)."""
    return hj.subject_nmm(SUBJECTS[wildcards.subject], wildcards.subject).to_dict()


def constant_outputs():
    return [f"results/constant/{name}{suffix}" for name in SUBJECTS for suffix in (".csv", "_nmm.json")]


# ---- Chapter 3: sensitivity sweeps (sensitivity.smk) -------------------------

SWEEP_TRIALS = hj.sensitivity_trials(config)


def sensitivity_outputs():
    return [f"results/sensitivity/{ref.subject}_trial{ref.nn}.csv" for ref in SWEEP_TRIALS]


# ---- Chapter 4: k(t) and B profiles (profiles.smk) ---------------------------


PROFILE_METHODS = config["profiles"]["methods"]
PROFILE_METHOD_NAMES = registry("profile_method").names()  # every method a profile file may be made with


def disturbance_refs(subjects=None):
    """(subject, trial number) of every disturbance trial."""
    return [(name, n) for name in (subjects or SUBJECTS) for n in TRIALS[name].get("disturbance", [])]


def profile_file(subject, n, method):
    return f"results/profiles/{subject}/trial{n:02d}.{method}.parquet"


def profile_params():
    """The profile problem's constants from config (thesis Eqs. 4.3-4.15)."""
    p = config["profiles"]
    steps = int(round(p["interval_s"] / config["analysis"]["dt"]))
    constraints = {"k_min": p["k_bounds"][0], "k_max": p["k_bounds"][1], "dk_max": p["dk_max"],
                   "ddk_max": p["ddk_max"], "interval_steps": steps, "optimize_damping": p["optimize_damping"],
                   "B_min": p["B_bounds"][0], "B_max": p["B_bounds"][1]}
    return {"constraints": constraints, "solver": p["solver"], "regularization": p["regularization"]["method"],
            "analysis_steps": int(round(p["analysis_s"] / config["analysis"]["dt"]))}


def profile_rows():
    return [f"results/profiles/rows/{s}_trial{n:02d}.{m}.json" for s, n in disturbance_refs() for m in PROFILE_METHODS]


def recovery_inputs(wildcards):
    """Profiles of the synthetic subjects and the folders holding their ground truth."""
    refs = disturbance_refs([s for s in SYNTHETIC if TRIALS[s].get("disturbance")])
    return {"profiles": [profile_file(s, n, m) for s, n in refs for m in PROFILE_METHODS],
            "truth": sorted({f"{hj.SYNTHETIC_ROOT}/{s}" for s, _ in refs})}


def profile_outputs():
    if not disturbance_refs():
        return []
    files = ["results/profiles/summary.csv"]
    files += [profile_file(s, n, m) for s, n in disturbance_refs() for m in PROFILE_METHODS]
    if any(TRIALS[s].get("disturbance") for s in SYNTHETIC):
        files.append("results/profiles/recovery.csv")
    return files


# ---- Chapter 5: predictive laws (laws.smk) -----------------------------------

# name -> training trials [{subject, trial}]; each trial checked to exist (humanjoint.config.law_models)
MODELS = {name: [{"subject": r.subject, "trial": r.trial} for r in refs] for name, refs in hj.law_models(config).items()}
LAW_ROLES = hj.law_roles(config)  # thesis role (model1, model2, combined) -> model name
LAW_PROFILE = config["laws"]["screen"]["profile_method"]


def model_file(model, name):
    return f"results/models/{model}/{name}"


def disturbance_file(subject, n):
    return f"results/trials/{subject}/disturbance/trial{int(n):02d}.parquet"


def model_train_inputs(wildcards):
    """Aligned per training trial: the 50 Hz trial, its Chapter 4 profile, its subject's constants and fits."""
    refs = MODELS[wildcards.model]
    return {
        "trials": [disturbance_file(r["subject"], r["trial"]) for r in refs],
        "profiles": [profile_file(r["subject"], r["trial"], LAW_PROFILE) for r in refs],
        "nmm": [f"results/constant/{r['subject']}_nmm.json" for r in refs],
        "constant": [f"results/constant/{r['subject']}.csv" for r in refs],
    }


def model_runtime(wildcards):
    """Minutes for one law_model job: ~10-30 s per training trial measured, so 5 + 5 per trial."""
    return 5 + 5 * len(MODELS[wildcards.model])


def performance_inputs(wildcards):
    """Every model's law; every trial of every subject with its subject's constants and per-trial fits."""
    return {
        "laws": [model_file(m, "law.json") for m in MODELS],
        "trials": trial_files(),
        "nmm": [f"results/constant/{s}_nmm.json" for s in SUBJECTS],
        "constant": [f"results/constant/{s}.csv" for s in SUBJECTS],
    }


def performance_runtime(wildcards):
    """Minutes for the law_performance job: ~2 ms per law and trial, plus the start; 2 + 1 per 5000."""
    return 2 + len(MODELS) * len(trial_files()) // 5000


def recovery_subjects(model):
    """The synthetic subjects among a model's training trials (their ground truth can be compared)."""
    return [s for s in dict.fromkeys(r["subject"] for r in MODELS[model]) if s in SYNTHETIC]


RECOVERY_MODELS = [m for m in MODELS if recovery_subjects(m)]
RECOVERY_SUBJECTS = list(dict.fromkeys(s for m in RECOVERY_MODELS for s in recovery_subjects(m)))


def law_recovery_inputs(wildcards):
    """Laws and performance of the models trained on synthetic subjects; those subjects' truth and trials."""
    subjects = RECOVERY_SUBJECTS
    return {
        "laws": [model_file(m, "law.json") for m in RECOVERY_MODELS],
        "performance": [model_file(m, "performance.csv") for m in RECOVERY_MODELS],
        "truth": [f"{hj.SYNTHETIC_ROOT}/{s}" for s in subjects],
        "trials": trial_files(task="disturbance", subjects=subjects),
        "nmm": [f"results/constant/{s}_nmm.json" for s in subjects],
        "constant": [f"results/constant/{s}.csv" for s in subjects],
    }


def law_outputs():
    files = []
    for model in MODELS:
        files += [model_file(model, name) for name in ("coefficients.csv", "law.json", "performance.csv", "step.csv")]
        if model in RECOVERY_MODELS:
            files.append(model_file(model, "recovery.csv"))
    return files


# ---- Sections 5.4, 7.1: validation (validation.smk) --------------------------


VALIDATION = config["validation"]


def validation_subjects():
    """Subjects with disturbance trials, each validated under every model."""
    return [s for s in SUBJECTS if TRIALS[s].get("disturbance")]


def validation_inputs(wildcards):
    """One model's law and one subject's disturbance trials, constants and per-trial fits."""
    s = wildcards.subject
    return {"law": model_file(wildcards.model, "law.json"),
            "trials": [disturbance_file(s, n) for n in TRIALS[s]["disturbance"]],
            "nmm": f"results/constant/{s}_nmm.json", "constant": f"results/constant/{s}.csv"}


def validation_rows():
    return [f"results/validation/rows/{m}_{s}.csv" for m in MODELS for s in validation_subjects()]


def mixed_inputs(wildcards):
    """The mixed model's terms (a fitted model's coefficients) and every disturbance trial with its profile."""
    refs = disturbance_refs()
    files = {"coefficients": model_file(VALIDATION["mixed_model"], "coefficients.csv"),
             "trials": [disturbance_file(s, n) for s, n in refs],
             "profiles": [profile_file(s, n, LAW_PROFILE) for s, n in refs]}
    truth = sorted({f"{hj.SYNTHETIC_ROOT}/{s}" for s, _ in refs if s in SYNTHETIC})
    if truth:
        files["truth"] = truth
    return files


def validation_synthetic():
    return any(s in SYNTHETIC for s in validation_subjects())


def validation_outputs():
    if not MODELS or not validation_subjects():
        return []
    files = ["results/validation/cross_subject.csv", "results/figures/cross_subject.png"]
    if VALIDATION["mixed_model"] in MODELS:
        files += ["results/validation/mixed_effects.csv", "results/figures/mixed_effects.png"]
    return files


# ---- Chapter 6: motor bench (bench.smk) --------------------------------------


def bench_law():
    """law.json of the model the bench runs, or None while no such model is configured."""
    name = config["bench"]["law_model"]
    return f"results/models/{name}/law.json" if name in (config.get("models") or {}) else None


def bench_outputs():
    if bench_law() is None:
        return []
    return [f"results/bench/{name}.csv" for name in ("step", "rotation", "summary")]


# ---- figures and tables (figures.smk) ----------------------------------------


FIGURE_DATA = hj.figure_choices(config)


def figure_data(kind):
    """(subject, trial number) a figure shows: kind "step" (Fig. 2.5, trial 0: all its step
    trials), "disturbance" (Figs 2.6, 2.7) or "sweep" (Figs 3.1-3.3); ("", 0) if none."""
    if kind == "step":
        return (FIGURE_DATA["step_subject"] or "", 0)
    ref = FIGURE_DATA["disturbance_trial"] if kind == "disturbance" else (SWEEP_TRIALS or [None])[0]
    return (ref.subject, ref.trial) if ref else ("", 0)


def figure_params(kind):
    """Params of a figure rule, also read by its caption: subject, trial, synthetic."""
    subject, trial = figure_data(kind)
    if kind == "profile":
        ref = FIGURE_DATA["profile_trial"]
        subject, trial = (ref.subject, ref.trial) if ref else ("", 0)
    return {"subject": subject, "trial": trial, "synthetic": bool(subject) and hj.is_synthetic(SUBJECTS[subject])}


def step_figure_inputs(wildcards):
    """Fig. 2.5: the representative subject's step trials and fitted constants."""
    name = FIGURE_DATA["step_subject"]
    return {"trials": trial_files(task="step", subjects=[name]), "nmm": f"results/constant/{name}_nmm.json"}


def disturbance_figure_inputs(wildcards):
    """Figs 2.6, 2.7: one disturbance trial, its subject's constants and per-trial fits."""
    ref = FIGURE_DATA["disturbance_trial"]
    return {"trial": f"results/trials/{ref.subject}/disturbance/trial{ref.nn}.parquet",
            "nmm": f"results/constant/{ref.subject}_nmm.json", "fits": f"results/constant/{ref.subject}.csv"}


def sweep_figure_inputs(wildcards):
    """Figs 3.1-3.3: the first sweep of sensitivity.trials."""
    ref = SWEEP_TRIALS[0]
    return {"sweep": f"results/sensitivity/{ref.subject}_trial{ref.nn}.csv",
            "trial": f"results/trials/{ref.subject}/disturbance/trial{ref.nn}.parquet",
            "nmm": f"results/constant/{ref.subject}_nmm.json"}


def ch2_ch3_figures():
    """Figs 2.5-2.7 and 3.1-3.3, those whose data the cohort has."""
    figures = []
    if FIGURE_DATA["step_subject"]:
        figures.append("results/figures/fig2_5.png")
    if FIGURE_DATA["disturbance_trial"]:
        figures += ["results/figures/fig2_6.png", "results/figures/fig2_7.png"]
    if SWEEP_TRIALS:
        figures += [f"results/figures/fig3_{n}.png" for n in (1, 2, 3)]
    return figures


def profile_figure_inputs(wildcards):
    """Figs 4.1, 4.2: the profiles of one trial (and its ground truth when synthetic)."""
    ref = FIGURE_DATA["profile_trial"]
    files = {m: profile_file(ref.subject, ref.trial, m) for m in PROFILE_METHODS}
    if ref.subject in SYNTHETIC:
        files["truth"] = f"{hj.SYNTHETIC_ROOT}/{ref.subject}"
    return files


def ch4_figures():
    """Figs 4.1 and 4.2 when the cohort has a disturbance trial."""
    if not FIGURE_DATA["profile_trial"]:
        return []
    return ["results/figures/fig4_1.png", "results/figures/fig4_2.png"]


def ch6_figures():
    return ["results/figures/fig6_4.png", "results/figures/fig6_5.png"] if bench_law() else []


LAW_OTHER_TRIAL = hj.other_subject_trial(config)  # Fig. 5.6


def law_table_keys():
    """Tables 5.1-5.5 the configured models can fill: 5.1 with any model, 5.2-5.4 per thesis role, 5.5 with any role."""
    if not MODELS:
        return []
    keys = ["table5_1"]
    keys += [f"table5_{n}" for role, n in (("model1", 2), ("model2", 3), ("combined", 4)) if role in LAW_ROLES]
    if LAW_ROLES:
        keys.append("table5_5")
    return keys


def law_table_outputs():
    return [f"results/tables/{key}.{ext}" for key in law_table_keys() for ext in ("csv", "md")]


def law_table_inputs(wildcards):
    return {kind: [model_file(m, name) for m in MODELS]
            for kind, name in (("coefficients", "coefficients.csv"), ("performance", "performance.csv"),
                               ("fit", "fit.json"))}


def law_figure_params(role, kind="train"):
    """Params of a Chapter 5 figure (also read by its caption): the model, its role, what data it shows."""
    model = LAW_ROLES.get(role, "")
    if kind == "step":
        subjects = [FIGURE_DATA["step_subject"] or ""]
    elif kind == "other":
        subjects = [LAW_OTHER_TRIAL.subject if LAW_OTHER_TRIAL else ""]
    else:
        subjects = list(dict.fromkeys(r["subject"] for r in MODELS.get(model, [])))
    synthetic = any(s and hj.is_synthetic(SUBJECTS[s]) for s in subjects)
    trials = ([LAW_OTHER_TRIAL.trial] if kind == "other" and LAW_OTHER_TRIAL else
              [r["trial"] for r in MODELS.get(model, [])] if kind == "train" else [])
    return {"model": model, "role": role, "subjects": subjects, "trials": trials, "synthetic": synthetic}


def law_figure_inputs(role, kind="train"):
    """Inputs of a Chapter 5 figure: the role's law, the trials shown, their subjects' constants and fits."""

    def inputs(wildcards):
        model = LAW_ROLES[role]
        if kind == "step":
            subject = FIGURE_DATA["step_subject"]
            refs = [(subject, None)]
            trials = trial_files(task="step", subjects=[subject])
        elif kind == "other":
            refs = [(LAW_OTHER_TRIAL.subject, LAW_OTHER_TRIAL.trial)]
            trials = [disturbance_file(*refs[0])]
        else:
            refs = [(r["subject"], r["trial"]) for r in MODELS[model]]
            trials = [disturbance_file(s, n) for s, n in refs]
        subjects = list(dict.fromkeys(s for s, _ in refs))
        return {"law": model_file(model, "law.json"), "trials": trials,
                "nmm": [f"results/constant/{s}_nmm.json" for s in subjects],
                "constant": [f"results/constant/{s}.csv" for s in subjects]}

    return inputs


def ch5_figures():
    """Figs 5.2-5.4 per thesis role, 5.5 (step response) and 5.6 (other subject) under the combined law."""
    figures = [f"results/figures/fig5_{n}.png" for role, n in (("model1", 2), ("model2", 3), ("combined", 4))
               if role in LAW_ROLES]
    if "combined" in LAW_ROLES and FIGURE_DATA["step_subject"]:
        figures.append("results/figures/fig5_5.png")
    if LAW_OTHER_TRIAL:
        figures.append("results/figures/fig5_6.png")
    return figures


def figure_outputs():
    return ch2_ch3_figures() + ch4_figures() + ch5_figures() + law_table_outputs() + ch6_figures()


# ---- everything ---------------------------------------------------------------


def all_outputs():
    return (
        trial_files()
        + constant_outputs()
        + sensitivity_outputs()
        + profile_outputs()
        + law_outputs()
        + validation_outputs()
        + bench_outputs()
        + figure_outputs()
    )
