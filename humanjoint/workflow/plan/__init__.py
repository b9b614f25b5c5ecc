"""What a configuration builds: every result path, and the inputs and parameters of every rule.

:class:`Plan` reads a checked configuration (:func:`humanjoint.workflow.config.validate_schema`,
then :func:`humanjoint.workflow.config.check_config`) once: its subjects and
their trials, the models and their roles, the figures' data. Its methods are
the rule files' input functions (they take Snakemake's ``wildcards``) and the
lists of outputs; ``workflow/rules/common.smk`` makes one ``PLAN``. Kept free
of Snakemake, so that tests and tools see the same plan as the workflow.

Result paths (docs/results.md) are written once, in :data:`PATHS` (:mod:`.paths`); each stage's
methods live in the module of that stage (:mod:`.profiles`, :mod:`.laws`, ...), beside its rule file's name.
"""

from __future__ import annotations

from .. import config as hj
from ..provenance import ROOT
from .bench import BenchPlan
from .constant import ConstantPlan
from .figures import FiguresPlan
from .kernels import KernelsPlan
from .laws import LawsPlan
from .paths import LAW_FIGURES, PATHS, POSITION_FIGURES, ROLE_NUMBER
from .profiles import ProfilesPlan
from .sensitivity import SensitivityPlan
from .summary import SummaryPlan
from .trials import TrialsPlan, subject_rule
from .validation import ValidationPlan


class Plan(KernelsPlan, TrialsPlan, ConstantPlan, SensitivityPlan, ProfilesPlan, LawsPlan, ValidationPlan, BenchPlan, FiguresPlan,
           SummaryPlan):
    """The jobs and result paths of one checked configuration."""

    def __init__(self, config: dict):
        self.config = config
        self.subjects = config["subjects"]
        self.trials = {name: hj.subject_trials(name, entry) for name, entry in self.subjects.items()}
        self.synthetic = [name for name, entry in self.subjects.items()
                          if hj.is_synthetic(entry) and "raw_dir" not in entry]
        self.sweep_trials = hj.sensitivity_trials(config)
        self.profile_methods = config["profiles"]["methods"]
        #: name -> training trials [{subject, trial}]; each trial checked to exist
        self.models = {name: [{"subject": r.subject, "trial": r.trial} for r in refs]
                       for name, refs in hj.law_models(config).items()}
        self.roles = hj.law_roles(config)  # thesis role (model1, model2, combined) -> model name
        self.law_profile = config["laws"]["screen"]["profile_method"]
        self.validation = config["validation"]
        self.figure_data = hj.figure_choices(config)
        self.other_trial = hj.other_subject_trial(config)  # Fig. 5.6
        self.model_tasks = hj.model_tasks(config)
        #: the thesis's (NMM) models and the models of position trials
        self.nmm_models = {m: refs for m, refs in self.models.items() if self.model_tasks[m] != "position"}
        self.position_models = {m: refs for m, refs in self.models.items() if self.model_tasks[m] == "position"}
        self.position = config["position"]
        self.position_trial = hj.position_figure_trial(config)
        self.recovery_models = [m for m in self.nmm_models if self.recovery_subjects(m)]
        self.recovery_subject_names = list(dict.fromkeys(s for m in self.recovery_models
                                                         for s in self.recovery_subjects(m)))

    # ---- package code: a rule's jobs re-run when the code its script imports changes ----

    def code(self, script: str) -> str:
        """Hash of the package modules ``workflow/scripts/<script>`` imports (:mod:`.provenance`), with the
        NMM's law clock (``analysis.law_clock``) where they include the simulator: another clock re-runs them."""
        from ..provenance import code_closure, code_hash

        path = ROOT.parent / "workflow" / "scripts" / script
        digest = code_hash(path)
        if "humanjoint.nmm.clock" in code_closure(path):
            digest += f"+law_clock={self.config['analysis'].get('law_clock', 'substep')}"
        return digest


    # ---- everything -----------------------------------------------------------------

    def all_outputs(self) -> list[str]:
        return (self.trial_files() + self.constant_outputs() + self.sensitivity_outputs() + self.profile_outputs()
                + self.law_outputs() + self.law_header_outputs() + self.validation_outputs() + self.bench_outputs()
                + self.figure_outputs()
                + ["results/summary.md"])


def load(config: dict, schema_path) -> Plan:
    """Check a raw configuration (schema once, defaults, cohort clones, checks across keys) and plan it."""
    hj.validate_schema(config, schema_path)
    config["subjects"] = hj.with_clones(config)  # `cohort:` adds virtual subjects (none by default)
    hj.check_config(config)
    return Plan(config)


__all__ = ["LAW_FIGURES", "PATHS", "POSITION_FIGURES", "ROLE_NUMBER", "Plan", "load", "subject_rule"]
