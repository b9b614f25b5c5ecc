"""The NMM's profile problem of one trial (thesis Sections 4.2-4.5): the paradigm's side of the profile contract.

:class:`NMMProfileProblem` is a :class:`humanjoint.profiles.base.ProfileProblem`:
a method's schedule hands it windows, each solved by the method's local
solver -- the exact-Jacobian Gauss-Newton iteration (:mod:`.gauss_newton`,
each step a QP on the dense Cholesky factor of its damped J'J), or the
finite-difference SLSQP baseline (:mod:`.slsqp`) -- on a simulation of the
NMM; the ``reml`` regularization adds a noise model and a smoothness penalty
(:mod:`.penalized`), whose posterior curvature gives the band.
"""

from __future__ import annotations

import time

import numpy as np

from ... import status as st
from ...io.trial import Trial
from ...nmm import NMMParams
from ...profiles.base import ProfileProblem, ProfileResult, Smoothing, band
from ...profiles.constraints import Constraints, ProfileConstraints, on_grid
from ...profiles.qp import QPError
from .problem import Problem, warm_up

#: the unknown torque's SD at the pilot's data-free start, as a share of the disturbance's RMS
TORQUE_START = 0.01


class NMMProfileProblem(ProfileProblem):
    """One disturbance trial's k(t) and B problem: the NMM's angle against the measured one (Eq. 4.14).

    Parameters
    ----------
    params : NMMParams
        Subject constants (the profile replaces K0 and, if optimized, B0).
    trial : Trial
        The 50 Hz trial; its first ``N`` samples are fitted.
    constraints : ProfileConstraints or Constraints
        The Chapter 4 constraints (physical ones are converted to the trial's step).
    k_start, B_start : float, optional
        Constant start values, e.g. the trial's optimized constant
        stiffness; default ``params.K0`` and ``params.B0``.
    filter_record : humanjoint.profiles.noise.FilterRecord, optional
        The trial's ingest filter, from which ``reml`` estimates its sensor noise.
    """

    lag = Problem.lag
    signal = "theta"
    capabilities = frozenset({"noise_model"})

    def __init__(self, params: NMMParams, trial: Trial, constraints: ProfileConstraints | Constraints,
                 k_start: float | None = None, B_start: float | None = None, filter_record=None):
        self.params, self.trial = params, trial
        self.c = on_grid(constraints, trial.dt)
        self.N = trial.n
        self.k_start = params.K0 if k_start is None else float(k_start)
        self.B_start = params.B0 if B_start is None else float(B_start)
        self.filter_record = filter_record

    def local_solver(self, method):
        """The method's solver, Gauss-Newton when it names none."""
        if method.solver is not None:
            return method.solver
        from .gauss_newton import GaussNewton

        return GaussNewton()

    def noise_model(self, regularization, method):
        """The trial's noise model at its data-free start (the fit's pilot estimates the weights), or None when
        the method's local solver is not Gauss-Newton (the SLSQP baseline solves the thesis's problem)."""
        from ...profiles.noise import sensor_noise
        from ...profiles.reml import spline_basis
        from .gauss_newton import GaussNewton
        from .penalized import NoiseModel

        if not isinstance(self.local_solver(method), GaussNewton):
            return None
        trial = self.trial
        if self.filter_record is None:
            raise ValueError(f"{trial.subject} trial {trial.number}: the reml regularization needs the ingest "
                             "filter of the trial (its metadata) to estimate the sensor noise")
        sensor = sensor_noise(trial.theta, trial.dt, self.filter_record)
        N = trial.n
        # data-free starts of the pilot: k'' (Eq. 4.9) as the prior SD of k's second
        # difference, and TORQUE_START of the disturbance's RMS as the unknown torque's SD
        torque_scale = max(TORQUE_START * float(np.sqrt(np.mean(trial.D**2))), 1e-9)
        lam_start = np.array([1.0 / self.c.ddk_max**2, 1.0 / torque_scale**2])
        lam, held = lam_start.copy(), None
        torque_sd = getattr(regularization, "torque_sd", None)
        if torque_sd is not None:  # the subject's torque noise, held: REML chooses k's smoothness alone
            lam[1], held = 1.0 / torque_sd**2, (False, True)
        return NoiseModel(sensor=sensor, basis_k=spline_basis(N, regularization.knot_steps),
                          basis_w=spline_basis(N, regularization.torque_knot_steps), lam=lam,
                          lam_start=lam_start, level=regularization.level, hyper_steps=regularization.hyper_steps,
                          hyper_tol=regularization.hyper_tol, held=held)

    def fit(self, method, smoothing: Smoothing | None = None) -> ProfileResult:
        """Optimize k(i) (and B per interval) with ``method``; with a noise model in ``smoothing`` the regularized
        problem (``reml``), else the plain SSE to the method's stopping rule (the thesis's problem)."""
        smoothing = smoothing or Smoothing()
        if smoothing.weight:
            raise ValueError(f"the nmm paradigm's profiles take no smoothness weight by hand (got "
                             f"{smoothing.weight!r}): its unpenalized problem is weight 0, its penalized one reml's")
        noise_model = smoothing.noise_model
        prefix = ("unregularized (the baseline solves the thesis's problem); "
                  if smoothing.regularized and noise_model is None else "")
        c, params, trial = self.c, self.params, self.trial
        problem = Problem(params, trial, c, method.h)
        problem.k[:] = problem.k_start = float(np.clip(self.k_start, c.k_min, c.k_max))
        problem.B[:] = float(np.clip(self.B_start, c.B_min, c.B_max))
        warm_up(params)
        start = time.perf_counter()
        try:
            theta0, ok0 = problem.simulate()
            if not ok0:
                raise QPError("the start profile (constant stiffness) diverges")
            # the stopping tolerance of every window refers to this one SSE
            problem.f_ref = float(np.sum((theta0 - trial.theta) ** 2))
            if noise_model is not None:
                from .penalized import pilot

                problem.reg = noise_model
                problem.v = np.zeros(noise_model.basis_w.shape[1])
                noise_model.lam, _ = pilot(problem)
            iterations, converged, message = method._solve(problem, self.local_solver(method))
            theta, ok = problem.simulate()
            status = st.OK if converged else st.NOT_CONVERGED
            if not ok:
                status, message = st.DIVERGED, f"the simulation with the final profile diverged; {message}"
        except QPError as exc:
            theta, ok = problem.simulate()
            iterations, status, message = 0, st.FAILED, str(exc)
        k_lo = k_hi = None
        noise: dict = {}
        if problem.reg is not None and status != st.FAILED:
            k_lo, k_hi, noise = _band(problem, c)
        seconds = time.perf_counter() - start
        sse = float(np.sum((theta - trial.theta) ** 2)) if ok else float("inf")
        return ProfileResult(k=problem.k.copy(), B=problem.B.copy(), B_steps=problem.B_steps(), model=theta, sse=sse,
                             status=status, iterations=iterations, seconds=seconds, message=prefix + message,
                             history=problem.history, k_lo=k_lo, k_hi=k_hi, noise=noise)


def _band(problem: Problem, c: ProfileConstraints):
    """The regularized fit's band (k +- z sd, within the k bounds) and its noise figures."""
    reg = problem.reg
    noise = {"sensor_raw_sd": float(reg.sensor.raw_sd), "sensor_grid_var": float(reg.sensor.grid_var),
             "sigma2": reg.sigma2, "level": float(reg.level), **reg.info}
    theta_w, ok_w = problem.simulate(with_torque=True)
    if ok_w:
        noise["sse_with_torque"] = float(np.sum((theta_w - problem.trial.theta) ** 2))
    if reg.band_sd is None:
        return None, None, noise
    k_lo, k_hi = band(problem.k, reg.band_sd, reg.level, c)
    return k_lo, k_hi, noise
