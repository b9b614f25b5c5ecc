"""A literal, slow reading of docs/model.md, used only to check the compiled simulator.

At every simulation step each channel's internal model starts from the
*delayed* measured state and is driven forward, step by step, by the efference
copy of the controller torque (docs/model.md, first form of the prediction). It
shares no code with :mod:`humanjoint.nmm.kernel`: it discretizes with
``scipy.linalg.expm`` and keeps the whole state and torque history. The
2-vector steps are written out in floats (a numpy 2x2 product per step of
every window made this the tests' slowest helper; the arithmetic is the same).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm


def zoh(K, B, J, h):
    A = np.array([[0.0, 1.0, 0.0], [-K / J, -B / J, 1.0 / J], [0.0, 0.0, 0.0]])
    E = expm(A * h)
    return E[:2, :2], E[:2, 2]


def simulate_reference(params, D_sub, target_sub, S, k_steps, B_steps, h=0.001, theta0=0.0, law=None,
                       law_signals=None, law_delay=1, law_every=None):
    """Reference NMM; inputs per simulation step, outputs on the analysis grid.

    ``law`` is a callable of the 7-signal vector; when given, ``k_steps`` is
    added to its output, which is clipped to [-50, 100]. The law is evaluated
    every ``law_every`` simulation steps (``S``, once per analysis step, by
    default; 1 for every step) from the state ``law_delay`` evaluations
    before and ``law_signals[j]`` (one row per evaluation: D, D', D'', target).
    """
    law_every = S if law_every is None else law_every
    J = params.J
    m_p = int(round(params.tau_p / h))
    m_v = int(round(params.tau_v / h))
    n_sub = len(D_sub)
    N = n_sub // S
    xs = [(float(theta0), 0.0)] * (n_sub + 1)  # (theta, omega) at every simulation step
    us = np.zeros(n_sub)
    steps = [None] * n_sub  # (F00, F01, F10, F11, G0, G1) of every simulation step
    integ = 0.0
    out = {"theta": np.zeros(N), "omega": np.zeros(N), "alpha": np.zeros(N), "k": np.zeros(N)}
    alphas = np.zeros(n_sub)
    k = None
    for n in range(n_sub):
        i, r = divmod(n, S)
        if n % law_every == 0 or r == 0:
            k = k_steps[i]
            if law is not None:
                j = n // law_every - law_delay
                if j < 0:
                    z = [theta0, 0.0, 0.0, *law_signals[0, :3], law_signals[0, 3] - theta0]
                else:
                    s = j * law_every
                    z = [*xs[s], alphas[s], *law_signals[j, :3], law_signals[j, 3] - xs[s][0]]
                k = float(np.clip(k + law(np.array(z)), -50.0, 100.0))
            F, Gm = zoh(k, B_steps[i], J, h)
            step = (float(F[0, 0]), float(F[0, 1]), float(F[1, 0]), float(F[1, 1]), float(Gm[0]), float(Gm[1]))
        steps[n] = step
        f00, f01, f10, f11, g0, g1 = step
        estimates = []
        for m in (m_p, m_v):
            start = max(n - m, 0)
            a, b = xs[start]
            for j in range(start, n):  # x <- F_j x + G_j u_j
                e00, e01, e10, e11, c0, c1 = steps[j]
                u_j = us[j]
                a, b = e00 * a + e01 * b + c0 * u_j, e10 * a + e11 * b + c1 * u_j
            estimates.append((a, b))
        xhat = (params.w_p * estimates[0][0] + params.w_v * estimates[1][0],
                params.w_p * estimates[0][1] + params.w_v * estimates[1][1])
        ref = target_sub[n - m_v] if n >= m_v else target_sub[0]
        e = ref - xhat[0]
        u = params.G * (params.Kp * e + params.Ki * integ - params.Kd * xhat[1])
        us[n] = u
        th, om = xs[n]
        alphas[n] = (u + D_sub[n] - k * th - B_steps[i] * om) / J
        if r == 0:
            out["theta"][i], out["omega"][i] = th, om
            out["alpha"][i] = (u + D_sub[n] - k * th - B_steps[i] * om) / J
            out["k"][i] = k
        integ += h * e
        v = u + D_sub[n]
        xs[n + 1] = (f00 * th + f01 * om + g0 * v, f10 * th + f11 * om + g1 * v)
    return out
