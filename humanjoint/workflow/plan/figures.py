"""The :class:`~humanjoint.workflow.plan.Plan` methods of one stage: the figures of every chapter and the tables and figures of imposed-position trials."""

from __future__ import annotations

from .. import config as hj
from .paths import PATHS, POSITION_FIGURES, ROLE_NUMBER


class FiguresPlan:
    """The figures of every chapter and the tables and figures of imposed-position trials. Mixed into :class:`~humanjoint.workflow.plan.Plan`, whose ``__init__`` sets the attributes read here."""

    # ---- figures (each chapter's rule file) ----------------------------------------

    @staticmethod
    def figure(name: str) -> str:
        return PATHS["figure"].format(name=name)

    def figure_params(self, kind: str) -> dict:
        """Params of a figure rule, also read by its caption: subject, trial, synthetic.

        ``kind``: ``step`` (Fig. 2.5: the step subject, trial 0 = all its step
        trials), ``disturbance`` (Figs 2.6, 2.7), ``sweep`` (Figs 3.1-3.3),
        ``profile`` (Figs 4.1, 4.2); ("", 0) when the cohort has no such data.
        """
        if kind == "step":
            subject, trial = self.figure_data["step_subject"] or "", 0
        else:
            ref = {"disturbance": self.figure_data["disturbance_trial"], "profile": self.figure_data["profile_trial"],
                   "sweep": (self.sweep_trials or [None])[0]}[kind]
            subject, trial = (ref.subject, ref.trial) if ref else ("", 0)
        return {"subject": subject, "trial": trial, "synthetic": bool(subject) and hj.is_synthetic(self.subjects[subject])}

    def step_figure_inputs(self, wildcards) -> dict:
        """Fig. 2.5: the representative subject's step trials and fitted constants."""
        name = self.figure_data["step_subject"]
        return {"trials": self.trial_files(task="step", subjects=[name]), "nmm": self.nmm_file(name)}

    def disturbance_figure_inputs(self, wildcards) -> dict:
        """Figs 2.6, 2.7: one disturbance trial, its subject's constants and per-trial fits."""
        ref = self.figure_data["disturbance_trial"]
        return {"trial": self.disturbance_file(ref.subject, ref.trial), "nmm": self.nmm_file(ref.subject),
                "fits": self.constants_file(ref.subject)}

    def sweep_figure_inputs(self, wildcards) -> dict:
        """Figs 3.1-3.3: the first sweep of sensitivity.trials."""
        ref = self.sweep_trials[0]
        return {"sweep": PATHS["sweep"].format(subject=ref.subject, nn=ref.nn),
                "trial": self.disturbance_file(ref.subject, ref.trial), "nmm": self.nmm_file(ref.subject)}

    def profile_figure_inputs(self, wildcards) -> dict:
        """Figs 4.1, 4.2: the profiles of one trial (and its ground truth when synthetic)."""
        ref = self.figure_data["profile_trial"]
        files = {m: self.profile_file(ref.subject, ref.trial, m) for m in self.profile_methods}
        if ref.subject in self.synthetic:
            files["truth"] = f"{hj.SYNTHETIC_ROOT}/{ref.subject}"
        return files

    def ch2_ch3_figures(self) -> list[str]:
        """Figs 2.5-2.7 and 3.1-3.3, those whose data the cohort has."""
        figures = ["fig2_5"] if self.figure_data["step_subject"] else []
        figures += ["fig2_6", "fig2_7"] if self.figure_data["disturbance_trial"] else []
        figures += ["fig3_1", "fig3_2", "fig3_3"] if self.sweep_trials else []
        return [self.figure(f) for f in figures]

    def ch4_figures(self) -> list[str]:
        """Figs 4.1 and 4.2 when the cohort has a disturbance trial."""
        return [self.figure(f) for f in ("fig4_1", "fig4_2")] if self.figure_data["profile_trial"] else []

    def law_figures(self) -> dict[str, tuple[str, str]]:
        """The Chapter 5 figures this config makes: name -> (thesis role whose law it shows, what data)."""
        figures = {f"fig5_{n}": (role, "train") for role, n in ROLE_NUMBER.items() if role in self.roles}
        if "combined" in self.roles and self.figure_data["step_subject"]:
            figures["fig5_5"] = ("combined", "step")
        if self.other_trial:
            figures["fig5_6"] = ("combined", "other")
        return figures

    def law_figure_params(self, role: str, kind: str = "train") -> dict:
        """Params of a Chapter 5 figure (also read by its caption): the model, its role, what data it shows."""
        model = self.roles.get(role, "")
        if kind == "step":
            subjects = [self.figure_data["step_subject"] or ""]
        elif kind == "other":
            subjects = [self.other_trial.subject if self.other_trial else ""]
        else:
            subjects = list(dict.fromkeys(r["subject"] for r in self.models.get(model, [])))
        synthetic = any(s and hj.is_synthetic(self.subjects[s]) for s in subjects)
        trials = ([self.other_trial.trial] if kind == "other" and self.other_trial else
                  [r["trial"] for r in self.models.get(model, [])] if kind == "train" else [])
        return {"model": model, "role": role, "subjects": subjects, "trials": trials, "synthetic": synthetic}

    def law_figure_inputs(self, role: str, kind: str = "train"):
        """The input function of a Chapter 5 figure: the role's law, the trials shown, their subjects' files."""

        def inputs(wildcards):
            model = self.roles[role]
            if kind == "step":
                subject = self.figure_data["step_subject"]
                subjects, trials = [subject], self.trial_files(task="step", subjects=[subject])
            elif kind == "other":
                subjects = [self.other_trial.subject]
                trials = [self.disturbance_file(self.other_trial.subject, self.other_trial.trial)]
            else:
                refs = [(r["subject"], r["trial"]) for r in self.models[model]]
                subjects = list(dict.fromkeys(s for s, _ in refs))
                trials = [self.disturbance_file(s, n) for s, n in refs]
            return {"law": self.model_file(model, "law.json"), "trials": trials,
                    "nmm": [self.nmm_file(s) for s in subjects], "constant": [self.constants_file(s) for s in subjects]}

        return inputs

    def ch5_figures(self) -> list[str]:
        return [self.figure(name) for name in self.law_figures()]

    def ch6_figures(self) -> list[str]:
        return [self.figure(f) for f in ("fig6_4", "fig6_5")] if self.bench_law() else []

    # ---- imposed-position trials: the trial table and the figures -----------------

    def position_subjects(self) -> list[str]:
        """The subjects with position trials."""
        return [s for s in self.subjects if self.trials[s].get("position")]

    def position_table_outputs(self) -> list[str]:
        if not self.position_subjects():
            return []
        return [PATHS["table"].format(name=n) for n in ("position_trials.csv", "position_trials.md",
                                                       "position_background.csv", "position_noise_scaling.csv")]

    def position_table_inputs(self, wildcards) -> dict:
        subjects = self.position_subjects()
        return {"trials": self.trial_files(task="position", subjects=subjects),
                "constant": [self.constants_file(s) for s in subjects],
                "profiles": [self.position_profile_file(s, n, "full") for s, n in self.position_refs(subjects)]
                if "full" in self.position_methods else []}

    def position_table_params(self) -> dict:
        subjects = self.position_subjects()
        return {"subjects": subjects, "synthetic": [s in self.synthetic for s in subjects],
                "joints": [self.subjects[s].get("joint", "elbow") for s in subjects]}

    def position_cycles(self) -> dict[tuple[str, int], float | str | list]:
        """(subject, position trial) -> its cycles, for the trials that declare them: a period [s] (``cycle_s``,
        ``trial_cycle_s``), ``"file"`` (the cycles its raw file marks) or a list of boundaries [s]
        (``trial_cycle_starts_s``, which wins)."""
        out = {}
        for s in self.position_subjects():
            entry = self.subjects[s]
            numbers = self.trials[s]["position"]
            per_trial = {int(k): v for k, v in (entry.get("trial_cycle_s") or {}).items()}
            starts = {int(k): [float(b) for b in v] for k, v in (entry.get("trial_cycle_starts_s") or {}).items()}
            for key, given in (("trial_cycle_s", per_trial), ("trial_cycle_starts_s", starts)):
                unknown = sorted(set(given) - set(numbers))
                if unknown:
                    raise ValueError(f"config subjects.{s}.{key}: trial(s) {unknown} are not among its position "
                                     f"trials {numbers}")
            for n, bounds in starts.items():
                if any(b >= a for a, b in zip(bounds[1:], bounds[:-1])):
                    raise ValueError(f"config subjects.{s}.trial_cycle_starts_s.{n}: the times must increase, got "
                                     f"{bounds}")
            for n in numbers:
                cycle = starts.get(n, per_trial.get(n, entry.get("cycle_s")))
                if cycle is not None:
                    out[(s, n)] = cycle if isinstance(cycle, (str, list)) else float(cycle)
        return out

    def position_phase_outputs(self) -> list[str]:
        """The phase model of every position trial with a cycle, and their table (none without cycles)."""
        cycles = self.position_cycles()
        if not cycles:
            return []
        return [PATHS["position_phase"].format(subject=s, nn=f"{n:02d}") for s, n in cycles] \
            + [PATHS["table"].format(name="position_phase.csv")] + self.position_phase_figures()

    def position_phase_figures(self) -> list[str]:
        """One figure per trial with a cycle: k, B, T0 over the phase."""
        return [self.position_figure(s, f"trial{n:02d}_phase") for s, n in self.position_cycles()]

    def position_phase_inputs(self, wildcards) -> dict:
        """The trials with a cycle and, when the ``full`` method runs, their whole-trial profiles (folded over the cycle)."""
        cycles = self.position_cycles()
        return {"trials": [self.trial_file(s, "position", n) for s, n in cycles],
                "profiles": [self.position_profile_file(s, n, "full") for s, n in cycles]
                if "full" in self.position_methods else []}

    def position_phase_params(self) -> dict:
        cycles = self.position_cycles()
        return {"subjects": [s for s, _ in cycles], "trials": [n for _, n in cycles],
                "cycles": list(cycles.values()), "synthetic": [s in self.synthetic for s, _ in cycles]}

    @staticmethod
    def position_figure(subject: str, name: str) -> str:
        return f"results/figures/position/{subject}_{name}.png"

    def position_figure_outputs(self) -> list[str]:
        return [self.position_figure(s, name) for s in self.position_subjects() for name in POSITION_FIGURES]

    def position_figure_trial_of(self, subject: str) -> int:
        """The trial a subject's single-trial figures show: ``position.figures.trial`` for its subject, else its first."""
        ref = self.position_trial
        return ref.trial if ref is not None and ref.subject == subject else self.trials[subject]["position"][0]

    def position_figure_inputs(self, wildcards) -> dict:
        """One subject's position trials, constants and profiles, and the position models trained on it."""
        s = wildcards.subject
        models = [m for m, refs in self.position_models.items() if any(r["subject"] == s for r in refs)]
        return {"trials": self.trial_files(task="position", subjects=[s]), "constant": self.constants_file(s),
                "profiles": [self.position_profile_file(s, n, m) for n in self.trials[s].get("position", [])
                             for m in self.position_methods],
                "laws": [self.model_file(m, "law.json") for m in models],
                "fits": [self.model_file(m, "fit.json") for m in models]}

    def position_figure_params(self, wildcards) -> dict:
        s = wildcards.subject
        models = [m for m, refs in self.position_models.items() if any(r["subject"] == s for r in refs)]
        return {"trial": self.position_figure_trial_of(s), "synthetic": s in self.synthetic, "models": models,
                "joint": self.subjects[s].get("joint", "elbow"), "methods": self.position_methods}

    def figure_outputs(self) -> list[str]:
        return self.ch2_ch3_figures() + self.ch4_figures() + self.ch5_figures() + self.law_table_outputs() \
            + self.ch6_figures() + self.position_table_outputs() + self.position_figure_outputs() \
            + self.position_phase_outputs()

