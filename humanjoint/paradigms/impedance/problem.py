"""Time-varying k(t) and B of an imposed-position trial: a quadratic program (docs/methods/position.md).

The torque model of docs/model.md ("Imposed-position trials") is linear in
k(i) and B_j, so the Chapter 4 problem becomes, on the task's grid::

    min  sum_i (y(i) - p(i) k(i) - ω(i) B_j(i) - ΔT0(t_i))^2 + λ sum_i (k(i) - k(i-1))^2
    s.t. the Chapter 4 constraints (:mod:`humanjoint.profiles.constraints`), k' and k'' converted to the task's step

with ``p = θ - θ_op`` and ``y = D - I α - T0`` (minus the reflex torque when
the pathway is on), I and T0 held at the trial's constant fit, and ``ΔT0(t)``
the background torque's slow departure from that constant: a cubic spline in
time whose knot spacing held-out prediction chooses (:mod:`.background`; one
constant when the background does not move). A whole-trial window (``full``)
fits its coefficients with k and B; shorter windows (``interval``) hold it at
the choice's own fit, which sees the whole trial. The whole-trial window also
refits the inertia (``refit_held``): a correction ΔI, its column α,
unpenalized like the spline, so that k(t) does not absorb the error of the
subject's I in this trial and the band holds its uncertainty
(docs/methods/position.md, "The band"; the reflex gains, which the same
columns could refit, stay held: their rectified channels trade with k). λ, the
smoothness weight, is chosen by the regularization
(:mod:`humanjoint.profiles.regularization`: the discrepancy principle by
default, with the noise variance of :meth:`PositionProblem.noise_variance`: from the operating-point model or
measured by local fits, :mod:`.noise`).

The penalty is on the first difference, the k' of Eq. 4.4 squared: its
smoothest profile is a constant (the constant fit), and a profile solved in
sequence (the interval method) then carries its level into the next window
instead of extrapolating a slope, as a second difference would.

:class:`PositionProblem` gives the window solve (:mod:`.banded`: banded
Cholesky, the damping eliminated by Woodbury, and its ``H^-1``); schedules,
constraints, QP and band are the shared ones of
:class:`humanjoint.profiles.linear.LinearProfileProblem`.
"""

from __future__ import annotations

import numpy as np

from ...io.trial import Trial
from ...profiles.constraints import Constraints, ProfileConstraints, on_grid
from ...profiles.linear import LinearProfileProblem, WindowSolve
from ...profiles.schedules import Window
from .banded import solve_window


class PositionProblem(LinearProfileProblem):
    """One trial's profile problem: the signals and the held parts of the torque model.

    Parameters
    ----------
    p : ndarray (N,)        perturbation θ - θ_op [rad]
    omega : ndarray (N,)    ω [rad/s]
    y : ndarray (N,)        torque less the held parts, ``D - I α - T0 - reflex`` [N m]
    data : ndarray (N,)     measured torque D [N m]
    dt : float              analysis step [s]
    B0 : float              the trial's constant damping [N m s/rad] (held when B is not optimized)
    K0 : float              the trial's constant stiffness [N m/rad]
    theta_op : ndarray (N,) operating angle [rad] (the noise estimate's operating-point model)
    constraints : Constraints or ProfileConstraints
        The Chapter 4 constraints (physical ones converted to ``dt``; default the paradigm's limits).
    T0 : float
        The held constant background torque [N m] (already out of ``y``; the profile's T0(t) adds to it).
    t0_knot_s : float, "auto" or None
        The background spline's knot spacing [s]: ``"auto"`` chosen by held-out prediction
        (:func:`.background.choose_knots`), a number fixed (inf: one constant, the constant fit's), None: T0 held
        at the constant fit (the background does not move).
    held_columns : ndarray (N, h), optional
        The regressors of the held parts the whole-trial window refits (module docstring: α for I), named by
        ``held_names`` with their held values ``held_values``; None: every held part stays at the constant fit.
    """

    lag = 0
    signal = "torque"
    noise_unit = "N^2 m^2"
    scale_name = "mean(p^2)"

    def __init__(self, p, omega, y, data, dt: float, B0: float, K0: float, theta_op=None,
                 constraints: Constraints | ProfileConstraints | None = None, T0: float = 0.0,
                 t0_knot_s: float | str | None = "auto", held_columns=None, held_names: tuple = (),
                 held_values: tuple = ()):
        from .paradigm import LIMITS

        if not (t0_knot_s is None or t0_knot_s == "auto" or (isinstance(t0_knot_s, (int, float)) and t0_knot_s > 0)):
            raise ValueError(f"t0_knot_s must be 'auto', a knot spacing > 0 s (inf: constant) or None (T0 held), "
                             f"got {t0_knot_s!r}")
        self.T0, self.t0_knot_s = float(T0), t0_knot_s
        self._background, self._basis, self._whole = None, None, None

        self.p, self.omega = np.asarray(p, dtype=float), np.asarray(omega, dtype=float)
        self.y, self.data = np.asarray(y, dtype=float), np.asarray(data, dtype=float)
        self.dt, self.B0, self.K0 = float(dt), float(B0), float(K0)
        self.theta_op = None if theta_op is None else np.asarray(theta_op, dtype=float)
        self.N = int(self.p.size)
        self.c = on_grid(LIMITS if constraints is None else constraints, self.dt)
        self.held_columns = None if held_columns is None else np.asarray(held_columns, dtype=float).reshape(self.N, -1)
        self.held_names, self.held_values = tuple(held_names), tuple(float(v) for v in held_values)
        if self.held_columns is not None and not (self.held_columns.shape[1] == len(self.held_names)
                                                  == len(self.held_values)):
            raise ValueError(f"held_columns has {self.held_columns.shape[1]} column(s) for {len(self.held_names)} "
                             f"name(s) and {len(self.held_values)} value(s)")

    @classmethod
    def from_trial(cls, trial: Trial, constants: dict, reflex: dict | None = None,
                   constraints: Constraints | ProfileConstraints | None = None,
                   t0_knot_s: float | str | None = "auto", refit_held: bool = True) -> PositionProblem:
        """The problem of ``trial`` with I, T0 (and the reflex pathway) held at ``constants`` (``K B I T0``), the
        background's slow part per ``t0_knot_s``; with ``refit_held`` the whole-trial window refits I (module
        docstring)."""
        from .constants import perturbation, torque
        from .reflex import reflex_torque

        data = torque(trial)
        alpha = np.asarray(trial.alpha, dtype=float)
        y = data - constants["I"] * alpha - constants["T0"] - reflex_torque(trial, reflex)
        held = dict(held_columns=alpha[:, None], held_names=("I",), held_values=(float(constants["I"]),))
        held = held if refit_held else {}
        return cls(perturbation(trial), np.asarray(trial.omega, dtype=float), y, data, trial.dt,
                   float(constants["B"]), float(constants["K"]), trial.target, constraints,
                   float(constants["T0"]), t0_knot_s, **held)

    @property
    def n(self) -> int:
        return self.N

    def scale(self) -> float:
        """``mean(p^2)`` [rad^2]: the data term's weight per step, the unit of λ."""
        return float(np.mean(self.p ** 2)) or 1.0

    # ---- the background's slow part (:mod:`.background`)
    def background(self):
        """The :class:`~.background.BackgroundChoice` of the trial (None when T0 is held), made once."""
        if self.t0_knot_s is None:
            return None
        if self._background is None:
            from .background import T0_KNOTS_S, choose_knots
            from .noise import window_for

            candidates = T0_KNOTS_S if self.t0_knot_s == "auto" else (float(self.t0_knot_s),)
            self._background = choose_knots(self.p, self.omega, self.y, self.dt, window_for(self.p, self.dt),
                                            candidates)
        return self._background

    def background_basis(self):
        """The chosen background spline's basis over the whole trial, sparse (N, q); None when T0 is held or
        the choice is one constant (the constant fit's T0 stands: the profile is that of T0 held)."""
        import math

        choice = self.background()
        if choice is None or math.isinf(choice.knot_s):
            return None
        if self._basis is None:
            from .background import spline_basis

            self._basis = spline_basis(self.N, self.dt, choice.knot_s)
        return self._basis

    def whole_basis(self):
        """The whole-trial window's free columns, sparse (N, q + h): the background spline's
        (:meth:`background_basis`), then the held parts' whose corrections it refits (``held_columns``, module
        docstring); None with neither. Made once: the regularization solves that window at every weight it tries."""
        if self._whole is None:
            spline = self.background_basis()
            if self.held_columns is None:
                return spline
            from scipy.sparse import csr_matrix, hstack

            extra = csr_matrix(self.held_columns)
            self._whole = extra if spline is None else hstack([spline, extra], format="csr")
        return self._whole

    # ---- the window solve and the prediction (LinearProfileProblem)
    def solve_window(self, window: Window, lam: float, held: tuple[float, ...]) -> WindowSolve:
        rows = window.steps
        whole = window.c0 == 0 and window.c1 == self.N
        p, w, y = self.p[rows], self.omega[rows], self.y[rows]
        choice, held_offset = self.background(), None
        basis = self.whole_basis() if whole else None  # the whole trial: the spline (and the held parts) with k, B
        if choice is not None and not (whole and self.background_basis() is not None):
            held_offset = choice.offset[rows]  # a shorter window sees too little of a slow spline: held
            y = y - held_offset
        refit = whole and self.held_columns is not None
        if self.c.optimize_damping:
            groups = self.groups()[rows] - window.groups[0]
        else:
            y = y - self.B0 * w
            groups = None
        solved = solve_window(p, w, y, lam, groups, held[-1] if held else None, basis)
        if held_offset is not None:
            solved.offset_of = (lambda _free: held_offset) if not refit else (lambda c: held_offset + basis @ c)
        return solved

    def _held_part(self, out: dict) -> tuple[np.ndarray, np.ndarray]:
        """What the refitted held parts add to the prediction [N m] per step and their corrections (empty when
        nothing was refitted), from a whole-trial run's free coefficients (the spline's first)."""
        free = out.get("free") or []
        if self.held_columns is None or len(free) != 1:
            return np.zeros(self.N), np.zeros(0)
        h = self.held_columns.shape[1]
        correction = np.asarray(free[0][-h:], dtype=float)
        return self.held_columns @ correction, correction

    def extras(self, out: dict) -> dict:
        """``T0`` [N m] per step (the held constant plus the spline), ``T0_knot_s`` [s] (NaN: T0 held) and the
        refitted held parts ``held`` (name -> value: ``I`` [kg m^2])."""
        choice = self.background()
        part, correction = self._held_part(out)
        held = {name: value + d for name, value, d in zip(self.held_names, self.held_values, correction)}
        return {"T0": self.T0 + out["offset"] - part, "T0_knot_s": float("nan") if choice is None else choice.knot_s,
                "held": held}

    def fit(self, method, smoothing=None):
        """:meth:`LinearProfileProblem.fit`, its message naming the background's choice and the refitted held
        parts."""
        result = super().fit(method, smoothing)
        choice = self.background()
        held = result.extras.get("held") or {}
        notes = [result.message, choice.describe() if choice is not None else ""]
        if held:
            notes.append("refitted with k(t): " + ", ".join(
                f"{name} {value:.4g} (held {before:.4g})"
                for (name, value), before in zip(held.items(), self.held_values)))
        result.message = "; ".join(m for m in notes if m)
        return result

    def residual(self, k: np.ndarray, B_steps: np.ndarray) -> np.ndarray:
        return self.y - (self.p * k + self.omega * B_steps)

    def model(self, resid: np.ndarray) -> np.ndarray:
        return self.data - resid

    def stiffness_input(self) -> np.ndarray:
        """The perturbation p [rad]: k multiplies it in the torque."""
        return self.p

    # ---- the noise of the discrepancy principle (and of the band)
    def noise_variance(self, source: str | None = None) -> tuple[float, str]:
        """The measurement-noise variance σ² [N^2 m^2] of the discrepancy principle and what it is.

        ``source`` (:data:`.noise.NOISE_SOURCES`; None: :data:`.noise.DEFAULT_NOISE`):
        ``operating_point`` (:meth:`operating_point_variance`), ``measured``
        (:func:`.noise.measured_variance`: pooled local fits in which k is any
        smooth function of time -- a quadratic within a window -- so k(t) may vary also at one operating angle)
        or ``measured_degree`` (the same, k's local degree 2, 3 or 4 chosen by held-out blocks,
        :func:`.noise.choose_degree`).
        """
        from .noise import DEGREES, check_noise, measured_variance

        source = check_noise(source)
        if source == "measured":
            return measured_variance(self)
        if source == "measured_degree":
            return measured_variance(self, degrees=DEGREES)
        return self.operating_point_variance()

    def operating_point_variance(self) -> tuple[float, str]:
        """σ² [N^2 m^2] from the operating-point model, and what it is.

        The residual variance (SSE / (n - parameters)) of the *operating-point
        model* ``y = k(θ_op) p + B ω [+ ΔT0(t)]``: the same held parts (I, T0, the reflex
        torque), one constant B, the chosen background spline (:meth:`background`), and k a cubic in θ_op when θ_op moves more
        than the perturbation (standard deviations), a constant otherwise. So
        the "noise" is everything a stiffness that depends only on where the
        joint is cannot explain: sensor noise, reflex and other non-intrinsic
        torque, unmodelled dynamics -- and every time variation of k that
        θ_op does not explain: at one operating angle k(t) comes out flat.
        """
        if self.theta_op is None:
            raise ValueError("the noise estimate needs the trial's operating angle (theta_op)")
        p, w, y = self.p, self.omega, self.y
        op = self.theta_op
        moving = np.std(op) > np.std(p)
        degree = 3 if moving else 0
        z = (op - op.mean()) / (np.std(op) or 1.0)
        X = np.column_stack([p * z ** d for d in range(degree + 1)] + [w])
        basis = self.background_basis()
        if basis is not None and basis.shape[1] > 1:  # the background's slow part is not noise either
            X = np.column_stack([X, basis.toarray()])
        coef, *_ = np.linalg.lstsq(X, y, rcond=None)
        r = y - X @ coef
        dof = max(p.size - X.shape[1], 1)
        what = ("k cubic in theta_op" if moving else "k constant (theta_op fixed)") + ", B constant"
        if basis is not None and basis.shape[1] > 1:
            what += ", T0 the chosen spline"
        return float(r @ r) / dof, f"the operating-point model ({what})"
