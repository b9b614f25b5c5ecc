"""The ``impedance`` paradigm: imposed-position trials, the torque predicted by the joint's intrinsic impedance."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

from ...profiles.constraints import Constraints
from ...profiles.methods import METHODS as ALL_METHODS
from ...profiles.regularization import REGULARIZATION as ALL_REGULARIZATION
from ..base import Paradigm, choices
from .noise import DEFAULT_NOISE

#: The task's own limits (docs/methods/position.md): a contracting ankle reaches 150-200 N m/rad, beyond the
#: elbow's [-50, 100]; k' and k'' the thesis's per 20 ms step, as rates.
LIMITS = Constraints(k_min=0.0, k_max=1000.0, B_min=0.0, B_max=20.0)

#: The profile methods its trials run (``position.profiles.methods``): both schedules, each window solved exactly.
METHODS = choices(ALL_METHODS, "position profile method", {"interval": {}, "full": {}}, ("interval", "full"))
#: Its regularizations (``position.profiles.regularization``): the discrepancy principle (σ² from
#: :data:`.noise.DEFAULT_NOISE` unless ``noise`` says otherwise), or a weight by hand (λ = 10^4 mean(p^2) unless given).
REGULARIZATION = choices(ALL_REGULARIZATION, "position profile regularization",
                         {"discrepancy": {"noise": DEFAULT_NOISE}, "fixed": {"weight": 1e4}}, ("discrepancy",))


class ImpedanceParadigm(Paradigm):
    """Imposed-position trials: the measured torque predicted by the joint's intrinsic impedance (docs/model.md,
    "Imposed-position trials"): ``D = I α + B ω + k (θ - θ_op) + T0``, linear in its parameters.

    Constants: K, B, T0 per trial and I per subject by least squares
    (:func:`humanjoint.paradigms.impedance.constants.fit_constants`). Profiles:
    each window one banded least-squares solve
    (:class:`humanjoint.paradigms.impedance.problem.PositionProblem`), a QP
    where it breaks a constraint. Laws: refitted and scored on the torque,
    exactly (:mod:`humanjoint.laws.position`).
    """

    name = "impedance"
    tasks = ("position",)
    signals = ("theta", "theta_op", "omega", "alpha", "T0")
    scored_signal = "torque"
    limits = LIMITS
    #: the registry's default (:data:`REGULARIZATION`), so that the paradigm and the schema's default are one name
    regularization = REGULARIZATION.default()
    local_solvers = ()
    capabilities = frozenset({"noise_variance", "weighted_sse"})

    def regularizations(self):
        """The discrepancy principle or a fixed weight (:data:`REGULARIZATION`)."""
        return REGULARIZATION

    def trial_constants(self, subject: str, trials: Sequence, *, inertia: str = "subject", reflex=None):
        """The subject's constant K, B, I, T0 per trial (:func:`humanjoint.paradigms.impedance.constants.fit_constants`),
        as the rows of ``constant/{subject}.csv``."""
        from .constants import constants_table, fit_constants

        fit = fit_constants(trials, inertia=inertia, reflex=reflex)
        held = any(r is not None for r in reflex) if isinstance(reflex, (list, tuple)) else reflex is not None
        return constants_table(subject, fit, inertia, held)

    def profile_problem(self, trial, constants: Mapping, constraints=None, *, reflex: Mapping | None = None,
                        t0_knot_s: float | str | None = "auto", refit_held: bool = True):
        """The trial's :class:`~humanjoint.paradigms.impedance.problem.PositionProblem`, I and T0 (and the reflex
        pathway ``reflex``) held at the trial's constant fit ``constants`` (``K B I T0``), the background's slow
        part per ``t0_knot_s`` (:mod:`.background`: ``"auto"`` chosen by held-out prediction), I refitted by the
        whole-trial window with ``refit_held``."""
        from .problem import PositionProblem

        return PositionProblem.from_trial(trial, constants, reflex, self.limits if constraints is None else constraints,
                                          t0_knot_s, refit_held)

    profile_extras = ("theta_op", "T0")

    def profile_frame(self, result, trial, min_abs: float = 0.0):
        """The shared profile table with ``theta_op`` [rad] and the fitted background ``T0`` [N m] per step."""
        import numpy as np

        from ...profiles.report import profile_frame

        data, x, extras = self.profile_signals(trial)
        extras["T0"] = np.asarray(result.extras.get("T0", np.full(trial.n, np.nan)), dtype=float)
        return profile_frame(result, trial, min_abs, signal=self.scored_signal, data=data, stiffness_input=x,
                             extras=extras)

    def profile_signals(self, trial):
        """The measured torque; the perturbation θ - θ_op, which k multiplies; the operating angle ``theta_op``."""
        import numpy as np

        from .constants import perturbation

        return np.asarray(trial.D, dtype=float), perturbation(trial), {"theta_op": np.asarray(trial.target, dtype=float)}

    def refit_law(self, terms: Sequence[str], training: Sequence, **settings):
        """The exact torque refit of ``terms``, B, I and a T0 offset per trial over ``training``
        (:class:`humanjoint.laws.position.PositionTraining` items): :func:`humanjoint.laws.position.refit_terms`
        (``k_bounds``)."""
        from ...laws.position import refit_terms

        return refit_terms(terms, training, **settings)

    def score_law(self, law, item, *, B: float, inertia: float, **settings):
        """The law on one trial, T0 refitted (``B``, ``inertia`` the model's): :func:`humanjoint.laws.position.score_law`."""
        from ...laws.position import score_law

        return score_law(law, B, inertia, item)

    def fit_law(self, training: Sequence, **settings):
        """Screen, torque refit and 3 % rule: :func:`humanjoint.laws.position.fit_position_law`."""
        from ...laws.position import fit_position_law

        return fit_position_law(training, **settings)
