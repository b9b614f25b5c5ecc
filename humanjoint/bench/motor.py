"""A DC motor with a 3D-printed arm under PD control and a software stiffness (thesis Chapter 6).

There is no rig on these machines, so the bench is simulated. Plant (Eq. 6.1)::

    J alpha = g_u u_PD + D_ext - g_k k(z) (theta - theta_rest) - B omega
    u_PD    = P (theta_ref - theta) - D_gain omega_dev        (Section 6.1.2: P = 0.8, D = 0.6)

stepped every ``h = 1e-4 s`` (the controller's limit, Section 6.1.2). The gain
blocks ``g_u`` and ``g_k`` restore the relative magnitudes of control signal and
stiffness that the NMM has (Section 6.2): with ``g_u = Kp_NMM / P = 7.5`` the
loop's controller stiffness is the NMM's 6 N m/rad beside a law of ~1 N m/rad.
The software spring is centred on the rest angle: 0 in the step test, the
moving set-point in the rotation test (the thesis plots theta minus the
desired trajectory); the law reads the deviation from it.

Motor constants (documented choices, not measurements): J = 2.0e-3 kg m^2
(Pittman 14204-class rotor, 1.8e-6 kg m^2, plus a 0.2 kg printed arm mass at
0.1 m), B = 1.0e-3 N m s/rad (bearing and brush friction); the current-mode
driver's electrical dynamics are taken as instantaneous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..nmm import StiffnessLaw

#: The NMM's proportional gain the bench's gain block reproduces [N m/rad] (docs/model.md).
NMM_KP = 6.0


@dataclass(frozen=True)
class MotorBench:
    """Constants of the simulated bench.

    Parameters
    ----------
    J : float        rotor + arm inertia [kg m^2]
    B : float        viscous friction [N m s/rad]
    P, D : float     PD gains of Section 6.1.2 [N m/rad], [N m s/rad]
    control_gain : float   gain block on the PD output [-]
    law_gain : float       gain block on the stiffness output [-]
    h : float        controller and integration step [s]
    k_min, k_max : float   bounds on the law's output [N m/rad]
    """

    J: float = 2.0e-3
    B: float = 1.0e-3
    P: float = 0.8
    D: float = 0.6
    control_gain: float = NMM_KP / 0.8
    law_gain: float = 1.0
    h: float = 1e-4
    k_min: float = -50.0
    k_max: float = 100.0

    def __post_init__(self) -> None:
        for name in ("J", "h"):
            if not getattr(self, name) > 0:
                raise ValueError(f"bench {name} must be > 0, got {getattr(self, name)!r}")
        for name in ("B", "P", "D", "control_gain", "law_gain"):
            if getattr(self, name) < 0:
                raise ValueError(f"bench {name} must be >= 0, got {getattr(self, name)!r}")

    def steady_state(self, k: float, theta_ref: float) -> float:
        """Resting angle of a step to ``theta_ref`` with constant stiffness ``k`` (spring at 0) [rad]."""
        gp = self.control_gain * self.P
        return gp * theta_ref / (gp + self.law_gain * k)

    def poles(self, k: float) -> np.ndarray:
        """Closed-loop poles with constant stiffness: roots of J s^2 + (B + g D) s + (g P + k)."""
        return np.roots([self.J, self.B + self.control_gain * self.D, self.control_gain * self.P + self.law_gain * k])


@dataclass
class BenchResult:
    """Bench trajectories, sampled every ``record_dt``."""

    t: np.ndarray
    theta: np.ndarray
    theta_ref: np.ndarray
    k: np.ndarray
    u: np.ndarray
    status: str = "ok"

    @property
    def deviation(self) -> np.ndarray:
        return self.theta - self.theta_ref


def simulate_bench(bench: MotorBench, t_end: float, reference, reference_rate, disturbance, d_disturbance,
                   dd_disturbance, *, stiffness: float | None = None, law: StiffnessLaw | None = None,
                   spring_follows_reference: bool = False, law_period: float | None = None,
                   record_dt: float = 1e-3, theta_limit: float = 50.0) -> BenchResult:
    """Step the bench from rest.

    Parameters
    ----------
    reference, reference_rate : callable t -> rad, rad/s
        Set-point and its rate.
    disturbance, d_disturbance, dd_disturbance : callable t -> N m, N m/s, N m/s^2
        External torque on the arm and its derivatives (read by the law).
    stiffness : float, optional
        Constant software stiffness [N m/rad] (when no law is given).
    law : StiffnessLaw, optional
        Stiffness law, evaluated every ``law_period`` seconds (default every
        step) on the signals one period old.
    spring_follows_reference : bool
        Centre the software spring on the set-point (rotation test) instead of 0.
    """
    h = bench.h
    n = int(round(t_end / h))
    every = max(1, int(round(record_dt / h)))
    period = 1 if law_period is None else max(1, int(round(law_period / h)))
    fn = law.compiled() if law is not None else None
    k = 0.0 if stiffness is None else float(stiffness)
    if law is None and stiffness is None:
        raise ValueError("give a constant stiffness or a law")
    g_u, g_k, P, Dg, J, B = bench.control_gain, bench.law_gain, bench.P, bench.D, bench.J, bench.B
    theta = omega = alpha = 0.0
    rec = {key: np.empty(n // every + 1) for key in ("t", "theta", "theta_ref", "k", "u")}
    held = None  # signals the law reads, one period old
    status = "ok"
    for i in range(n + 1):
        t = i * h
        ref, ref_rate = reference(t), reference_rate(t)
        rest, rest_rate = (ref, ref_rate) if spring_follows_reference else (0.0, 0.0)
        dev, dev_rate = theta - rest, omega - rest_rate
        d_ext = disturbance(t)
        if fn is not None and i % period == 0:
            current = (dev, dev_rate, alpha, d_ext, d_disturbance(t), dd_disturbance(t), ref - theta)
            k = fn(*(held if held is not None else current))  # at t = 0 the resting state is the old sample
            held = current
        u = P * (ref - theta) - Dg * dev_rate
        alpha = (g_u * u + d_ext - g_k * k * dev - B * omega) / J
        if i % every == 0:
            j = i // every
            rec["t"][j], rec["theta"][j], rec["theta_ref"][j], rec["k"][j], rec["u"][j] = t, theta, ref, k, u
        # semi-implicit Euler: stable for the bench's ~60 rad/s modes at h = 1e-4 s
        omega += h * alpha
        theta += h * omega
        if not abs(theta - rest) <= theta_limit:
            status = "diverged"
            break
    m = min(i // every + 1, rec["t"].size)
    return BenchResult(**{key: value[:m] for key, value in rec.items()}, status=status)


def step_test(bench: MotorBench, *, stiffness=None, law=None, step_deg: float = 20.0, t_step: float = 0.5,
              t_end: float = 3.0, law_period=None) -> BenchResult:
    """The ~20 degree step of Section 6.2.1 (Fig. 6.4); no external torque."""
    size = np.deg2rad(step_deg)
    zero = lambda t: 0.0  # noqa: E731
    return simulate_bench(bench, t_end, lambda t: size if t >= t_step else 0.0, zero, zero, zero, zero,
                          stiffness=stiffness, law=law, law_period=law_period)


def rotation_test(bench: MotorBench, *, stiffness=None, law=None, speed: float = 0.2, amplitude: float = 0.4,
                  t_end: float = 30.0, law_period=None) -> BenchResult:
    """The rubber-band test of Section 6.2.2 (Fig. 6.5): the set-point turns at ``speed`` rad/s
    while the band pulls with ``D(t) = -amplitude cos(4 pi t / 30 + 1)`` N m (Eq. 6.2)."""
    w = 4 * np.pi / 30
    return simulate_bench(
        bench, t_end, lambda t: speed * t, lambda t: speed,
        lambda t: -amplitude * np.cos(w * t + 1), lambda t: amplitude * w * np.sin(w * t + 1),
        lambda t: amplitude * w**2 * np.cos(w * t + 1),
        stiffness=stiffness, law=law, spring_follows_reference=True, law_period=law_period,
    )


def run_bench(bench: MotorBench, law: StiffnessLaw, constant_k: float, step_deg: float, step_t_end: float,
              speed: float, amplitude: float, rotation_t_end: float, nmm_dt: float = 0.02):
    """Both tests of Section 6.2 with constant stiffness, the law on the bench (updated every
    1e-4 s step) and the law as the NMM runs it (updated every ``nmm_dt``, one update old).

    Returns ``(step, rotation, summary)`` DataFrames.
    """
    import pandas as pd

    cases = {"constant": {"stiffness": constant_k}, "law": {"law": law},
             "law_nmm_dt": {"law": law, "law_period": nmm_dt}}
    frames, rows = {}, []
    for test, fn, kwargs in (("step", step_test, {"step_deg": step_deg, "t_end": step_t_end}),
                             ("rotation", rotation_test, {"speed": speed, "amplitude": amplitude,
                                                          "t_end": rotation_t_end})):
        columns = {}
        for name, case in cases.items():
            r = fn(bench, **case, **kwargs)
            columns["t"] = r.t
            columns["theta_ref"] = r.theta_ref
            columns[f"theta_{name}"] = r.theta
            columns[f"k_{name}"] = r.k
            dev = r.deviation
            rows.append({"test": test, "case": name, "status": r.status,
                         "final_theta": float(r.theta[-1]), "max_abs_deviation": float(np.max(np.abs(dev))),
                         "rms_deviation": float(np.sqrt(np.mean(dev**2))), "k_min": float(r.k.min()),
                         "k_max": float(r.k.max())})
        n = min(len(v) for v in columns.values())
        frames[test] = pd.DataFrame({key: value[:n] for key, value in columns.items()})
    summary = pd.DataFrame(rows)
    if len(frames["step"]):
        summary.loc[summary.test == "step", "steady_state_constant"] = bench.steady_state(constant_k,
                                                                                          np.deg2rad(step_deg))
    return frames["step"], frames["rotation"], summary
