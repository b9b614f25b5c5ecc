"""The :class:`~humanjoint.workflow.plan.Plan` methods of one stage: chapter 4: the profiles of every paradigm's trials, their summary and recovery (profiles.smk)."""

from __future__ import annotations

from .. import config as hj
from .paths import PATHS


class ProfilesPlan:
    """Chapter 4: the profiles of every paradigm's trials, their summary and recovery (profiles.smk). Mixed into :class:`~humanjoint.workflow.plan.Plan`, whose ``__init__`` sets the attributes read here."""

    # ---- Chapter 4: profiles (profiles.smk) ----------------------------------------

    def disturbance_refs(self, subjects=None) -> list[tuple[str, int]]:
        """(subject, trial number) of every disturbance trial."""
        return [(name, n) for name in (subjects or self.subjects) for n in self.trials[name].get("disturbance", [])]

    @staticmethod
    def profile_file(subject: str, n: int, method: str) -> str:
        return PATHS["profile"].format(subject=subject, nn=f"{int(n):02d}", method=method)

    def profile_params(self) -> dict:
        """The profile problem's constants from config (thesis Eqs. 4.3-4.15)."""
        p, dt = self.config["profiles"], self.config["analysis"]["dt"]
        constraints = {"k_min": p["k_bounds"][0], "k_max": p["k_bounds"][1], "dk_max": p["dk_max"],
                       "ddk_max": p["ddk_max"], "interval_steps": int(round(p["interval_s"] / dt)),
                       "optimize_damping": p["optimize_damping"], "B_min": p["B_bounds"][0],
                       "B_max": p["B_bounds"][1]}
        method = p["regularization"]["method"]
        return {"constraints": constraints, "solver": p["solver"], "regularization": method,
                "regularization_settings": p["regularization"].get(method, {}),
                "min_abs_theta": p["recovery_min_abs_theta_rad"], "analysis_steps": int(round(p["analysis_s"] / dt))}

    def profile_rows(self) -> list[str]:
        """Every profile's summary row: the disturbance trials', then the position trials'."""
        return [PATHS["profile_row"].format(subject=s, nn=f"{n:02d}", method=m)
                for s, n in self.disturbance_refs() for m in self.profile_methods] + self.position_profile_rows()

    # ---- the controller identified with the profiles (profiles.smk, docs/methods/controller.md) ----

    def controller_subjects(self) -> list[str]:
        """With ``profiles.controller: joint``, the subjects with two or more disturbance trials (one held out)."""
        if self.config["profiles"].get("controller", "step") != "joint":
            return []
        return [s for s in self.subjects if len(self.disturbance_refs([s])) >= 2]

    def controller_file(self, subject: str) -> str:
        """The NMM constants the profiles and laws of ``subject`` use: the jointly identified ones under
        ``profiles.controller: joint``, else (and for a subject with one disturbance trial) the step-fitted ones."""
        if subject in self.controller_subjects():
            return PATHS["controller_nmm"].format(subject=subject)
        return self.nmm_file(subject)

    def controller_inputs(self, wildcards) -> dict:
        """A subject's disturbance and step trials, its step-fitted constants and per-trial constant fits."""
        s = wildcards.subject
        return {"trials": self.trial_files(task="disturbance", subjects=[s]) + self.trial_files(task="step", subjects=[s]),
                "nmm": self.nmm_file(s), "constant": self.constants_file(s)}

    def controller_params(self) -> dict:
        """``profiles.controller_joint`` (its profile method ``method``, the rest JointSettings)."""
        return dict(self.config["profiles"].get("controller_joint") or {})

    def controller_outputs(self) -> list[str]:
        return [PATHS[k].format(subject=s) for s in self.controller_subjects()
                for k in ("controller_nmm", "controller_rounds")]

    # ---- one job per subject (profiles.smk): every profile of its trials, of every paradigm ----

    def profile_subjects(self) -> list[str]:
        """The subjects with disturbance or position trials (one profile job each)."""
        return [s for s in self.subjects if self.disturbance_refs([s]) or self.position_refs([s])]

    def profile_jobs(self, subject: str) -> dict[str, list[dict]]:
        """One subject's profiles by task: per trial and method, the trial's file and the two files it makes."""
        disturbance = [{"trial": self.disturbance_file(s, n), "method": m, "profile": self.profile_file(s, n, m),
                        "row": PATHS["profile_row"].format(subject=s, nn=f"{n:02d}", method=m)}
                       for s, n in self.disturbance_refs([subject]) for m in self.profile_methods]
        position = [{"trial": self.trial_file(s, "position", n), "method": m,
                     "profile": self.position_profile_file(s, n, m),
                     "row": PATHS["position_profile_row"].format(subject=s, nn=f"{n:02d}", method=m)}
                    for s, n in self.position_refs([subject]) for m in self.position_methods]
        return {"disturbance": disturbance, "position": position}

    def profile_subject_inputs(self, subject: str) -> dict:
        """A subject's trials that get profiles, its constants (the NMM's, when it has disturbance trials) and fits."""
        jobs = self.profile_jobs(subject)
        files = {"trials": list(dict.fromkeys(j["trial"] for task in jobs.values() for j in task)),
                 "constant": self.constants_file(subject)}
        if jobs["disturbance"]:
            files["nmm"] = self.controller_file(subject)
        return files

    def profile_subject_outputs(self, subject: str) -> list[str]:
        return [j[kind] for task in self.profile_jobs(subject).values() for j in task for kind in ("profile", "row")]

    def profile_runtime(self, subject: str) -> int:
        """Minutes for one subject's profile job: ~0.3-0.7 s per solve measured, at most ~30 s; 5 + 1 per solve."""
        return 5 + sum(len(task) for task in self.profile_jobs(subject).values())

    # ---- imposed-position trials: profiles (profiles.smk) ------------------------------

    def position_refs(self, subjects=None) -> list[tuple[str, int]]:
        """(subject, trial number) of every position trial."""
        names = self.subjects if subjects is None else subjects  # an empty list is no subject, not every subject
        return [(name, n) for name in names for n in self.trials[name].get("position", [])]

    @property
    def position_methods(self) -> list[str]:
        return list(self.position["profiles"]["methods"])

    @staticmethod
    def position_profile_file(subject: str, n: int, method: str) -> str:
        return PATHS["position_profile"].format(subject=subject, nn=f"{int(n):02d}", method=method)

    def position_profile_rows(self) -> list[str]:
        return [PATHS["position_profile_row"].format(subject=s, nn=f"{n:02d}", method=m)
                for s, n in self.position_refs() for m in self.position_methods]

    def position_profile_params(self) -> dict:
        """The position profile problem from config: the task's bounds, the thesis's k', k'' per 20 ms converted."""
        p, pos = self.config["profiles"], self.position["profiles"]
        dt = self.config["analysis"]["dt"]
        constraints = {"k_min": pos["k_bounds"][0], "k_max": pos["k_bounds"][1], "dk_max_per_s": p["dk_max"] / dt,
                       "ddk_max_per_s2": p["ddk_max"] / dt ** 2, "interval_s": p["interval_s"],
                       "optimize_damping": pos["optimize_damping"], "B_min": pos["B_bounds"][0],
                       "B_max": pos["B_bounds"][1]}
        method = pos["regularization"]["method"]
        return {"constraints": constraints, "regularization": method,
                "settings": dict(pos["regularization"].get(method) or {}), "reflex": self.position["constant"]["reflex"]}

    def synthetic_position_refs(self) -> list[tuple[str, int]]:
        return self.position_refs([s for s in self.synthetic if self.trials[s].get("position")])

    def position_recovery_inputs(self, wildcards) -> dict:
        """Position profiles and constants of the synthetic subjects, and the folders holding their ground truth."""
        refs = self.synthetic_position_refs()
        subjects = list(dict.fromkeys(s for s, _ in refs))
        return {"profiles": [self.position_profile_file(s, n, m) for s, n in refs for m in self.position_methods],
                "constant": [self.constants_file(s) for s in subjects],
                "truth": [f"{hj.SYNTHETIC_ROOT}/{s}" for s in subjects],
                "trials": self.trial_files(task="position", subjects=subjects)}

    def synthetic_disturbance_refs(self) -> list[tuple[str, int]]:
        return self.disturbance_refs([s for s in self.synthetic if self.trials[s].get("disturbance")])

    def recovery_inputs(self, wildcards) -> dict:
        """Profiles of the synthetic subjects and the folders holding their ground truth."""
        refs = self.synthetic_disturbance_refs()
        return {"profiles": [self.profile_file(s, n, m) for s, n in refs for m in self.profile_methods],
                "truth": sorted({f"{hj.SYNTHETIC_ROOT}/{s}" for s, _ in refs})}

    # ---- recovery targets: both paradigms' synthetic trials, one definition (profiles.smk) ----

    def recovery_targets_refs(self) -> dict[str, list[tuple[str, int]]]:
        """Per paradigm's task, the synthetic trials whose profiles of the targets' method the build makes."""
        method = self.config["profiles"]["recovery_targets"]["method"]
        refs = {}
        if method in self.profile_methods and self.synthetic_disturbance_refs():
            refs["disturbance"] = self.synthetic_disturbance_refs()
        if method in self.position_methods and self.synthetic_position_refs():
            refs["position"] = self.synthetic_position_refs()
        return refs

    def recovery_targets_inputs(self, wildcards) -> dict:
        """The scored profiles, per paradigm, and the folders of their subjects' ground truth."""
        method = self.config["profiles"]["recovery_targets"]["method"]
        refs = self.recovery_targets_refs()
        files = {"disturbance": [self.profile_file(s, n, method) for s, n in refs.get("disturbance", [])],
                 "position": [self.position_profile_file(s, n, method) for s, n in refs.get("position", [])]}
        subjects = dict.fromkeys(s for task in refs.values() for s, _ in task)
        return {**files, "truth": [f"{hj.SYNTHETIC_ROOT}/{s}" for s in subjects]}

    def recovery_targets_outputs(self) -> list[str]:
        if not self.recovery_targets_refs():
            return []
        return [PATHS["table"].format(name="recovery_targets.csv"), PATHS["table"].format(name="recovery_targets.md")]

    def profile_outputs(self) -> list[str]:
        if not self.disturbance_refs() and not self.position_refs():
            return []
        files = ["results/profiles/summary.csv", *self.controller_outputs()]
        files += [self.profile_file(s, n, m) for s, n in self.disturbance_refs() for m in self.profile_methods]
        if self.synthetic_disturbance_refs():
            files.append("results/profiles/recovery.csv")
        files += [self.position_profile_file(s, n, m) for s, n in self.position_refs() for m in self.position_methods]
        if self.synthetic_position_refs():
            files.append("results/profiles/position_recovery.csv")
        return files + self.recovery_targets_outputs()

