"""How a law is scored on a trial it was not fitted on, declared once in :data:`STRATEGIES` (thesis 5.4, 7.1).

One registry for every paradigm. An entry is a :class:`Strategy`: one idea
(the law as fitted; its terms refitted on the other trials; ...) and, for
each paradigm that has it, the function that runs it there:

``nmm``
    ``(humanjoint.validation.cross.Fold) -> (SSE on the held-out trial, status)``,
    run on every fold of a subject by :func:`humanjoint.validation.cross.validate_model`
    (``results/validation/cross_subject.csv``);
``impedance``
    ``(humanjoint.validation.position.PositionFold) -> row or None`` (the held-out
    trial's score, the law's terms, whether the law was trained on it; None: the
    strategy does not score that trial), run on every position trial
    by :func:`humanjoint.validation.position.validate_position_model`
    (``results/validation/position/{model}.csv``).

Config ``validation.strategies`` names the strategies to run (default: every
one registered ``default=True``); each paradigm runs those of them it has.
Entries and their functions load lazily: reading the names imports nothing.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import import_module

from ..registry import Registry


class Strategy:
    """One validation strategy: the paradigms that have it, each with ``"module:function"`` running it there.

    ``Strategy(nmm="humanjoint.validation.cross:as_is", impedance="humanjoint.validation.position:as_is")``.
    """

    def __init__(self, **runs: str) -> None:
        if not runs or not all(isinstance(v, str) and ":" in v for v in runs.values()):
            raise ValueError(f"a strategy names, per paradigm, the 'module:function' that runs it; got {runs!r}")
        self.runs = dict(runs)

    @property
    def paradigms(self) -> tuple[str, ...]:
        return tuple(self.runs)

    def function(self, paradigm: str) -> Callable:
        """The function running this strategy in ``paradigm`` (imported on first use)."""
        if paradigm not in self.runs:
            raise ValueError(f"this strategy has no {paradigm!r} form; it has {', '.join(self.runs)}")
        module, _, attribute = self.runs[paradigm].partition(":")
        return getattr(import_module(module), attribute)

    def __repr__(self) -> str:
        return f"Strategy({', '.join(f'{k}={v!r}' for k, v in self.runs.items())})"


#: name -> :class:`Strategy`; config ``validation.strategies``.
STRATEGIES = Registry("validation strategy")
STRATEGIES.register("as_is", Strategy(nmm="humanjoint.validation.cross:as_is",
                                      impedance="humanjoint.validation.position:as_is"), default=True,
                    description="the law as fitted: with the subject's constants (nmm), with the model's B and I on "
                                "every position trial (impedance)")
STRATEGIES.register("refit_constants", Strategy(nmm="humanjoint.validation.cross:with_refit_constants"), default=True,
                    description="the law kept, the subject's constants re-fitted with it on the fold")
STRATEGIES.register("refit_law", Strategy(nmm="humanjoint.validation.cross:with_refit_law"), default=True,
                    description="the law's terms kept, its coefficients re-fitted in closed loop on the fold")
STRATEGIES.register("refit_subject", Strategy(nmm="humanjoint.validation.cross:with_refit_subject"), default=True,
                    description="the law's coefficients and the subject's identifiable controller constants "
                                "re-fitted together on the fold and the subject's step trials")
STRATEGIES.register("constants_only", Strategy(nmm="humanjoint.validation.cross:constants_only"), default=True,
                    description="control: constant stiffness, K0 and the same constants re-fitted on the fold")
STRATEGIES.register("leave_one_out", Strategy(impedance="humanjoint.validation.position:leave_one_out"), default=True,
                    description="each training trial left out: the law's terms, B, I refitted on the others")
STRATEGIES.register("halves", Strategy(impedance="humanjoint.validation.position:halves"), default=True,
                    description="each training ramp-and-hold trial cut in two: the whole law method on the first "
                                "half, scored on the second")
STRATEGIES.register("halves_quadratic", Strategy(impedance="humanjoint.validation.position:halves_quadratic"),
                    default=True, description="the baseline on the same halves: k a quadratic of theta_op by least "
                                              "squares of the first half's torque")
STRATEGIES.register("rescreen", Strategy(impedance="humanjoint.validation.position:rescreen"),
                    description="opt-in: each training trial left out, the whole law method (screen of the others' "
                                "profiles, refit, 3 % rule) re-run on the others")


def for_paradigm(paradigm: str, names: Sequence[str] | None = None) -> dict[str, Callable]:
    """The strategies of ``names`` (default: the registry's defaults) that ``paradigm`` has, in order, by name.

    An unknown name is refused; a known one the paradigm does not have is left out.
    """
    names = list(STRATEGIES.defaults() if names is None else names)
    entries = {name: STRATEGIES.get(name) for name in names}  # unknown names fail here, before any refit
    return {name: strategy.function(paradigm) for name, strategy in entries.items() if paradigm in strategy.paradigms}
