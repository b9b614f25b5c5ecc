"""The :class:`~humanjoint.workflow.plan.Plan` methods of one stage: raw and analysis-rate trials (synth.smk, ingest.smk)."""

from __future__ import annotations

import re
import types

from .. import config as hj
from .paths import PATHS


def subject_rule(stage: str, subject: str) -> str:
    """The name of one subject's rule of a stage (``ingest_S1``): a Python name, one per subject.

    Subject names are ``[A-Za-z0-9_-]+``; a ``-`` becomes ``_``, and a name
    that would then be another subject's gets the hex of its own bytes.
    """
    name = re.sub(r"\W", "_", subject)
    return f"{stage}_{name}" if name == subject else f"{stage}_{name}_{subject.encode().hex()}"


class TrialsPlan:
    """Raw and analysis-rate trials (synth.smk, ingest.smk). Mixed into :class:`~humanjoint.workflow.plan.Plan`, whose ``__init__`` sets the attributes read here."""

    # ---- trials (synth.smk, ingest.smk) ------------------------------------------

    def synth_runtime(self, wildcards) -> int:
        """Minutes for one synth_subject job: ~0.3-1 s per trial measured, so 2 + 1 per 20 trials."""
        return 2 + sum(len(n) for n in self.trials[wildcards.subject].values()) // 20

    def raw_trial(self, wildcards) -> str:
        """Path of one trial's raw file."""
        entry = self.subjects[wildcards.subject]
        return str(hj.raw_trial_path(wildcards.subject, entry, wildcards.task, int(wildcards.nn)))

    def ingest_input(self, wildcards) -> str:
        """The raw file of a real trial, or the folder rule synth_subject writes it into."""
        if wildcards.subject in self.synthetic:
            return f"{hj.SYNTHETIC_ROOT}/{wildcards.subject}"
        return self.raw_trial(wildcards)

    def downloads(self) -> list[dict]:
        """The published files rule ``fetch_raw`` downloads: per recording with a ``url``, its subject, task,
        target path (``{raw_dir}/{file}``), URL, SHA-256 (humanjoint/workflow/fetch.py) and the record the rule
        writes (``results/raw/{subject}_{task}.fetched.json``).

        The record, not the raw file, is the rule's output: Snakemake deletes a job's outputs before it
        runs the job, and it re-runs a ``script:`` job whose output is older than its script, so a file
        the user put in ``raw_dir`` by hand (as the offline message asks) or fetched before a ``git pull``
        would be deleted, and without network not fetched again. Only the downloader ever writes the raw file.
        """
        out = []
        for name, entry in self.subjects.items():
            for task, spec in (entry.get("recordings") or {}).items():
                if spec.get("url"):
                    out.append({"subject": name, "task": task, "path": str(hj.raw_dir(name, entry) / spec["file"]),
                                "url": spec["url"], "sha256": spec["sha256"],
                                "record": PATHS["fetched"].format(subject=name, task=task)})
        return out

    # ---- one job per subject (ingest.smk): its trials, each as ingest_trial reads and writes it ----

    def ingest_subjects(self) -> list[str]:
        """The subjects that have trials (one ingest job each)."""
        return [s for s in self.subjects if any(self.trials[s].values())]

    def ingest_jobs(self, subject: str) -> list[dict]:
        """Every trial of one subject: task, number, raw file, reading options, metadata, and the Parquet file it makes."""
        jobs = []
        for task, numbers in self.trials[subject].items():
            for n in numbers:
                w = types.SimpleNamespace(subject=subject, task=task, nn=f"{n:02d}")
                jobs.append({"task": task, "trial": n, "raw": self.raw_trial(w), "options": self.raw_options(w),
                             "meta": self.trial_metadata(w), "out": self.trial_file(subject, task, n)})
        return jobs

    def ingest_subject_input(self, subject: str) -> list[str]:
        """A real subject's raw files (once each: several trials may share one .mat file), or its synthetic folder.

        A published file (a recording with a ``url``) is named by rule ``fetch_raw``'s record instead, which
        exists once the file is there with its pinned checksum (:meth:`downloads`).
        """
        if subject in self.synthetic:
            return [f"{hj.SYNTHETIC_ROOT}/{subject}"]
        fetched = {d["path"]: d["record"] for d in self.downloads() if d["subject"] == subject}
        return list(dict.fromkeys(fetched.get(job["raw"], job["raw"]) for job in self.ingest_jobs(subject)))

    def ingest_runtime(self, subject: str) -> int:
        """Minutes for one subject's ingest job: ~0.1-2 s per trial measured (a long 1 kHz trial the most), 2 + 1 per 20."""
        return 2 + len(self.ingest_jobs(subject)) // 20

    def trial_metadata(self, wildcards) -> dict:
        """Provenance stored in the analysis trial's Parquet: per subject, never the ground truth."""
        entry = self.subjects[wildcards.subject]
        meta = {"subject": wildcards.subject, "task": wildcards.task, "trial": int(wildcards.nn),
                "synthetic": hj.is_synthetic(entry), "height_m": entry.get("height_m"), "mass_kg": entry.get("mass_kg")}
        if wildcards.task == "position":
            meta["joint"] = entry.get("joint", "elbow")
        return meta

    def raw_options(self, wildcards) -> dict:
        """How one raw trial is read: the subject's channel names, its nldat object, its torque sign."""
        return hj.raw_options(self.subjects[wildcards.subject], wildcards.task, int(wildcards.nn))

    @staticmethod
    def trial_file(subject: str, task: str, n: int) -> str:
        return PATHS["trial"].format(subject=subject, task=task, nn=f"{int(n):02d}")

    def trial_files(self, task: str | None = None, subjects=None) -> list[str]:
        """Analysis-trial files of the given task (all tasks by default)."""
        return [self.trial_file(name, t, n) for name in (subjects or self.subjects)
                for t, numbers in self.trials[name].items() if task in (None, t) for n in numbers]

    def disturbance_file(self, subject: str, n: int) -> str:
        return self.trial_file(subject, "disturbance", n)

