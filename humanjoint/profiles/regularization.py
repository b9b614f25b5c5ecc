"""How closely a profile is fitted to its trial, declared once in :data:`REGULARIZATION` for every paradigm.

A regularization chooses a :class:`~.base.Smoothing` for a profile problem
(:meth:`Regularization.choose`) and fits the profile with it
(:meth:`Regularization.fit`); it asks of the problem only what it lists in
:attr:`Regularization.requires`, and a paradigm's problem offers what its
forward model allows (:attr:`~.base.ProfileProblem.capabilities`).

``fixed``: the smoothness weight is given by hand (``weight``), the same for
every trial -- nothing about how closely the profile fits is chosen from the
trial's data. ``weight`` is λ in units of the data term's weight per step
(:meth:`~.base.ProfileProblem.scale`); 0, the default, is no penalty: the
Chapter 4 problem as the thesis posed it, fitted under its constraints alone
(an iterative solve, the NMM's, to the method's stopping rule; a linear one,
the impedance's, exactly).

``reml``: the data choose (a forward model with a noise model, the NMM's).
Each trial's profile minimizes its misfit over a noise model plus a
smoothness penalty (:mod:`humanjoint.paradigms.nmm.penalized`): the sensor
noise is estimated from the trial's own spectrum (:mod:`.noise`), an unknown
torque on the arm and the smoothness of k(t) get weights that maximize the
trial's restricted likelihood (:mod:`.reml`). A whole-trial fit (``full``)
also returns the pointwise band of k(t) from the same curvature.

``discrepancy``: the data choose (a problem linear in k, the impedance's). λ
is the largest smoothness weight whose residual is no larger than the
measurement noise's expected SSE, ``n σ²``: the profile varies only as far as
the data demand; σ² is the problem's own estimate (:meth:`~.base.ProfileProblem.noise_variance`; ``noise``
names one where the problem has several: the impedance's ``operating_point`` and ``measured``,
docs/methods/position.md). The band is drawn with the same σ², times the long-run variance factor of the
profile's score by default (``band``: :data:`~.base.BAND_RULES`, :mod:`.longrun`).
"""

from __future__ import annotations

import math
import time
from abc import ABC, abstractmethod

import numpy as np

from ..registry import Registry
from .base import ProfileResult, Smoothing, check_band


def _level(level) -> float:
    if not (isinstance(level, (int, float)) and 0 < level < 1):
        raise ValueError(f"level must lie in (0, 1), got {level!r}")
    return float(level)


class Regularization(ABC):
    """How closely a profile fits: ``choose(problem, method)`` a :class:`~.base.Smoothing`, ``fit`` the profile."""

    name = "base"
    #: the :attr:`~.base.ProfileProblem.capabilities` it needs of a problem
    requires: frozenset = frozenset()

    @abstractmethod
    def choose(self, problem, method) -> Smoothing:
        """The smoothing of ``problem``'s profile by ``method``."""

    def fit(self, problem, method) -> ProfileResult:
        """The profile of ``problem`` by ``method`` with the chosen smoothing."""
        return problem.fit(method, self.choose(problem, method))


class Fixed(Regularization):
    """A smoothness weight given by hand, the same for every trial (module docstring).

    Parameters
    ----------
    weight : float
        λ in units of the problem's data-term weight per step
        (:meth:`~.base.ProfileProblem.scale`, ``mean(p^2)`` for the impedance); 0: no penalty.
    level : float
        Coverage of the band, where the problem estimates a noise variance to draw one with.
    band : str
        How the band scales with the noise (:data:`~.base.BAND_RULES`; :attr:`~.base.Smoothing.band`).
    """

    name = "fixed"

    def __init__(self, weight: float = 0.0, level: float = 0.95, band: str = "long_run") -> None:
        if not (isinstance(weight, (int, float)) and math.isfinite(weight) and weight >= 0):
            raise ValueError(f"weight must be a finite number >= 0, got {weight!r}")
        self.weight = float(weight)
        self.level = _level(level)
        self.band = check_band(band)

    def choose(self, problem, method) -> Smoothing:
        started = time.perf_counter()
        noise = problem.noise_variance()[0] if "noise_variance" in problem.capabilities else float("nan")
        if not self.weight:
            return Smoothing(0.0, noise, self.level, "no smoothness penalty (fixed)", started=started, band=self.band)
        return Smoothing(problem.scale() * self.weight, noise, self.level,
                         f"lambda {self.weight:g} x {problem.scale_name} fixed by hand", started=started,
                         band=self.band)


class RestrictedLikelihood(Regularization):
    """The noise model's weights by REML, the sensor noise from the trial's spectrum (docs/methods/chapter4.md).

    Parameters
    ----------
    knot_steps : int
        Spacing of the cubic-spline knots of k(t) in a whole-trial fit, in
        analysis steps (1: one value per step, as the thesis).
    torque_knot_steps : int
        Spacing of the knots of the unknown torque, in analysis steps.
    level : float
        Coverage of the pointwise band of k(t).
    hyper_tol : float
        The weights have settled when REML's balance holds to this (relative).
    hyper_steps : int
        Newton steps of the weights per check of a nearly settled fit.
    torque : {"subject", "trial"}
        Whose the unknown torque's SD is: ``trial`` (default), each trial's own REML estimate; ``subject``,
        one value for all of a subject's disturbance trials, the median of their own estimates (a first pass).
        The profile stage does the pooling (:func:`humanjoint.workflow.stages.profiles.subject_settings`);
        docs/methods/chapter4.md, "Whose torque noise".
    torque_sd : float, optional
        The unknown torque's SD [N m] held in the fit (REML then chooses k's smoothness alone); None: estimated.
    """

    name = "reml"
    requires = frozenset({"noise_model"})
    #: values of ``torque``
    TORQUE_SCOPES = ("subject", "trial")

    def __init__(self, knot_steps: int = 3, torque_knot_steps: int = 4, level: float = 0.95,
                 hyper_tol: float = 0.01, hyper_steps: int = 2, torque: str = "trial",
                 torque_sd: float | None = None):
        for name, value in (("knot_steps", knot_steps), ("torque_knot_steps", torque_knot_steps),
                            ("hyper_steps", hyper_steps)):
            if int(value) != value or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if not 0 < hyper_tol < 1:
            raise ValueError(f"hyper_tol must lie in (0, 1), got {hyper_tol!r}")
        self.knot_steps = int(knot_steps)
        self.torque_knot_steps = int(torque_knot_steps)
        self.level = _level(level)
        self.hyper_tol = float(hyper_tol)
        self.hyper_steps = int(hyper_steps)
        if torque not in self.TORQUE_SCOPES:
            raise ValueError(f"torque must be one of {list(self.TORQUE_SCOPES)}, got {torque!r}")
        if torque_sd is not None and not (float(torque_sd) > 0 and np.isfinite(float(torque_sd))):
            raise ValueError(f"torque_sd must be a positive SD [N m] or None, got {torque_sd!r}")
        self.torque = torque
        self.torque_sd = None if torque_sd is None else float(torque_sd)

    def choose(self, problem, method) -> Smoothing:
        """The problem's noise model at its data-free start (None where the method cannot use one: the
        problem then fits unregularized and says so)."""
        return Smoothing(level=self.level, noise_model=problem.noise_model(self, method), regularized=True)


class Discrepancy(Regularization):
    """λ by the discrepancy principle (module docstring).

    Parameters
    ----------
    decades : (float, float)
        Search range of ``log10(λ / scale)``; the ends are taken when the
        noise SSE lies outside what the range can reach (the message says so).
    tol : float
        Width of the final bracket in decades.
    noise_scale : float
        Multiplies the estimated noise variance: 1 is the principle; the trial
        table of scaled noise estimates (``results/tables/position_noise_scaling.csv``)
        shows what a smaller estimate would give.
    level : float
        Coverage of the pointwise band.
    noise : str or None
        Which of the problem's noise estimates σ² comes from
        (:meth:`~.base.ProfileProblem.noise_variance`; None: its default); the band uses the same σ².
    band : str
        How the band scales with that σ² (:data:`~.base.BAND_RULES`): ``long_run`` (the default) times the
        long-run variance factor of the profile's score, ``white`` as it is (:attr:`~.base.Smoothing.band`).
    """

    name = "discrepancy"
    requires = frozenset({"noise_variance", "weighted_sse"})

    def __init__(self, decades: tuple[float, float] = (-4.0, 12.0), tol: float = 0.02, noise_scale: float = 1.0,
                 level: float = 0.95, noise: str | None = None, band: str = "long_run") -> None:
        lo, hi = decades
        if not lo < hi or tol <= 0 or not noise_scale > 0:
            raise ValueError(f"decades must be (lower, upper) with lower < upper, tol and noise_scale > 0, got "
                             f"{decades}, {tol}, {noise_scale}")
        if noise is not None and not isinstance(noise, str):
            raise ValueError(f"noise must name a noise estimate of the profile problem, got {noise!r}")
        self.noise = noise
        self.band = check_band(band)
        self.decades = (float(lo), float(hi))
        self.tol = float(tol)
        self.noise_scale = float(noise_scale)
        self.level = _level(level)

    def choose(self, problem, method) -> Smoothing:
        started = time.perf_counter()
        noise, what = problem.noise_variance() if self.noise is None else problem.noise_variance(self.noise)
        noise *= self.noise_scale
        target = problem.N * noise
        scale = problem.scale()
        solves = 0

        def sse(u: float) -> float:
            nonlocal solves
            solves += 1
            return problem.sse(method, scale * 10.0 ** u)

        lo, hi = self.decades
        grid = np.arange(lo, hi + 1e-9, 2.0)
        values = [sse(u) for u in grid]
        below = [i for i, v in enumerate(values) if v <= target]
        how = f"noise variance {noise:.4g} {problem.noise_unit} from {what}"
        if not below:
            u = lo
            note = f"even the roughest profile (10^{lo:g}) leaves more than the noise SSE {target:.4g}"
        elif below[-1] == len(grid) - 1:
            u = hi
            note = f"the smoothest profile (10^{hi:g}) already fits within the noise SSE {target:.4g}"
        else:
            a, b = grid[below[-1]], grid[below[-1] + 1]
            while b - a > self.tol:
                mid = 0.5 * (a + b)
                if sse(mid) <= target:
                    a = mid
                else:
                    b = mid
            u = a
            note = f"{problem.signal} SSE matched to the noise SSE {target:.4g}"
        message = f"lambda 10^{u:.2f} x {problem.scale_name} by the discrepancy principle: {note}; {how}"
        return Smoothing(scale * 10.0 ** u, noise, self.level, message, solves, started=started, band=self.band)


#: name -> regularization class (``fit(problem, method)`` returns the profile); ``default``: the config's default.
REGULARIZATION = Registry("profile regularization")
REGULARIZATION.register("reml", RestrictedLikelihood, default=True,
                        description="noise model from the data: sensor noise from the spectrum, torque noise and "
                                    "smoothness by restricted maximum likelihood; bands for whole-trial fits")
REGULARIZATION.register("fixed", Fixed,
                        description="a smoothness weight given by hand (default 0: none, the thesis's problem)")
REGULARIZATION.register("discrepancy", Discrepancy,
                        description="the discrepancy principle: the smoothest profile whose residual is the noise's")
