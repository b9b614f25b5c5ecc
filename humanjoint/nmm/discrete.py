"""The discretization primitives of the NMM simulator (docs/model.md, "Time grid and discretization").

The plant's exact zero-order hold over one simulation step, the torque read
between analysis samples, and the value of a stiffness law; the kernels of
:mod:`.kernel` and :mod:`.jacobian` share them.
"""

from __future__ import annotations

import numpy as np
from numba import njit

N_SIGNALS = 7  # theta omega alpha D dD ddD err


@njit(cache=True)
def zoh_plant(K, B, J, h):
    """Exact zero-order-hold discretization of the plant over ``h`` seconds.

    Plant (docs/model.md): ``J alpha = u + D - K theta - B omega``. Returns the
    transition ``F = expm(A h)`` (as four scalars, row major) and the input
    vector ``Gam = int_0^h expm(A s) ds b`` with ``b = (0, 1/J)``.
    Scaling and squaring with a degree-16 Taylor series; no division by K, so
    K = 0 and K < 0 are handled alike.
    """
    a10 = -K / J * h
    a11 = -B / J * h
    b1 = h / J
    norm = max(abs(a10), h + abs(a11))  # 1-norm of A h
    s = 0
    while norm > 0.25:
        norm *= 0.5
        s += 1
    scale = 0.5**s
    x01 = h * scale
    x10 = a10 * scale
    x11 = a11 * scale
    g1 = b1 * scale
    # Taylor: F = sum X^k / k!, Gam = sum X^k / (k+1)! (0, g1)
    f00 = 1.0
    f01 = 0.0
    f10 = 0.0
    f11 = 1.0
    t00 = 1.0
    t01 = 0.0
    t10 = 0.0
    t11 = 1.0
    gam0 = 0.0
    gam1 = g1
    for k in range(1, 17):
        n00 = (t00 * 0.0 + t01 * x10) / k
        n01 = (t00 * x01 + t01 * x11) / k
        n10 = (t10 * 0.0 + t11 * x10) / k
        n11 = (t10 * x01 + t11 * x11) / k
        t00, t01, t10, t11 = n00, n01, n10, n11
        f00 += t00
        f01 += t01
        f10 += t10
        f11 += t11
        gam0 += t01 * g1 / (k + 1)
        gam1 += t11 * g1 / (k + 1)
        # the remaining terms are below double precision of F (norm <= 1/4 after scaling)
        if abs(t00) + abs(t01) + abs(t10) + abs(t11) < 1e-18:
            break
    for _ in range(s):
        # [F, Gam] o [F, Gam] = [F F, F Gam + Gam]
        ng0 = f00 * gam0 + f01 * gam1 + gam0
        ng1 = f10 * gam0 + f11 * gam1 + gam1
        n00 = f00 * f00 + f01 * f10
        n01 = f00 * f01 + f01 * f11
        n10 = f10 * f00 + f11 * f10
        n11 = f10 * f01 + f11 * f11
        f00, f01, f10, f11 = n00, n01, n10, n11
        gam0, gam1 = ng0, ng1
    return f00, f01, f10, f11, gam0, gam1


@njit(cache=True)
def grid_to_substeps(D, dt, N, S, h):
    """``np.interp(arange(N * S) * h, arange(len(D)) * dt, D)``, operation for operation (so bit for bit the
    same), without the search: the torque of ``N`` analysis steps on their ``S`` simulation steps each."""
    M = D.size
    out = np.empty(N * S)
    x_last = (M - 1) * dt
    for i in range(N):
        j0 = min(i, M - 1)
        x0 = j0 * dt
        slope0 = (D[j0 + 1] - D[j0]) / ((j0 + 1) * dt - x0) if j0 + 1 < M else 0.0
        for r in range(S):
            n = i * S + r
            x = n * h
            j, xj, slope = j0, x0, slope0
            if x < xj:  # the float product fell just below the grid time: the search's answer
                j -= 1
                xj = j * dt
                slope = (D[j + 1] - D[j]) / ((j + 1) * dt - xj)
            if x >= x_last:
                out[n] = D[M - 1]
            elif x == xj:
                out[n] = D[j]
            else:
                out[n] = slope * (x - xj) + D[j]
    return out


@njit(cache=True)
def _law_value(exps, coefs, z):
    total = 0.0
    for t in range(coefs.shape[0]):
        term = coefs[t]
        for s in range(N_SIGNALS):
            p = exps[t, s]
            v = z[s]
            for _ in range(p):
                term *= v
        total += term
    return total
