"""Compiled core of the NMM simulator (docs/model.md; thesis Section 2.4).

Discrete model on the simulation step ``h`` (substep ``n``, analysis step
``i = n // S`` with ``S = dt / h``):

* plant, exact zero-order hold over a substep with K_i, B_i held::

      x[n+1] = F_i x[n] + Gam_i (u[n] + D[n]),   x = (theta, omega)

* forward model of channel c (delay ``m_c`` substeps): the estimate misses
  exactly the disturbance of the last ``m_c`` substeps::

      xhat_c[n] = x[n] - y_c[n],  y_c[n] = sum_{j=n-m_c}^{n-1} Phi(n, j+1) Gam D[j]

* fused estimate ``xhat = w_p xhat_p + w_v xhat_v``; target seen through
  vision ``r[n] = theta_ref[n - m_v]``; PID on ``e_c = r - thetahat``::

      u[n] = G (Kp e_c[n] + Ki I[n] - Kd omegahat[n]),  I[n+1] = I[n] + h e_c[n]

The window sums ``y_c`` are evaluated exactly but in O(1) work per substep:
because F is constant over an analysis step, the part of the window lying in
earlier analysis steps is a short product of per-step transitions
``M_l = F_l^S`` and per-step contributions, recomputed at every analysis step
(never carried by a long recursion, which would amplify round-off whenever the
open-loop plant is unstable, i.e. K < 0). One backward pass over the last
steps builds the products for every window start both channels need in the
step, and each channel's window start is advanced substep by substep (no
integer division in the inner loop).
"""

from __future__ import annotations

import numpy as np
from numba import njit

N_SIGNALS = 7  # theta omega alpha D dD ddD err

STATUS_OK = 0
STATUS_DIVERGED = 1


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


@njit(cache=True)
def simulate_kernel(
    D_sub,
    target_sub,
    S,
    k_base,
    B_steps,
    law_exps,
    law_coefs,
    law_signals,
    law_delay,
    J,
    Kp,
    Ki,
    Kd,
    G,
    w_p,
    w_v,
    m_p,
    m_v,
    h,
    theta0,
    omega0,
    k_min,
    k_max,
    theta_limit,
    out_theta,
    out_omega,
    out_alpha,
    out_k,
    out_u,
):
    """Simulate the NMM over ``N = len(k_base)`` analysis steps.

    Parameters
    ----------
    D_sub, target_sub : ndarray, shape (N*S,)
        Torque acting on the plant [N m] and target theta_ref [rad] per substep.
    S : int
        Substeps per analysis step.
    k_base : ndarray, shape (N,)
        Stiffness per analysis step [N m/rad] added to the law's output.
    B_steps : ndarray, shape (N,)
        Damping per analysis step [N m s/rad].
    law_exps, law_coefs : ndarray, shapes (n_terms, 7) and (n_terms,)
        Stiffness law; ``n_terms = 0`` for none.
    law_signals : ndarray, shape (N, 4)
        Measured D, dD, ddD, theta_ref on the analysis grid, read by the law.
    law_delay : int
        Analysis steps between the signals a law reads and the k it sets (>= 1).
    m_p, m_v : int
        Feedback delays in substeps.

    Returns
    -------
    status, fail_step, n_pinned : int
        ``status`` is STATUS_OK or STATUS_DIVERGED (|theta| > theta_limit or not
        finite, first at analysis step ``fail_step``; later outputs are NaN);
        ``n_pinned`` counts steps where a law's output was clipped to a bound.
    """
    N = k_base.shape[0]
    wsum = w_p + w_v
    has_law = law_coefs.shape[0] > 0
    # per-step history: M_l = F_l^S and suffix sums H_l[q]
    Mh = np.empty((N, 4))
    Hh = np.zeros((N, S + 1, 2))
    P = np.empty((S + 1, 4))
    R = np.zeros((S + 1, 2))
    z = np.zeros(N_SIGNALS)
    ms = np.array([m_p, m_v])
    ws = np.array([w_p, w_v])
    la_first = np.zeros(2, dtype=np.int64)
    cur_la = np.zeros(2, dtype=np.int64)
    cur_qa = np.zeros(2, dtype=np.int64)
    bT = np.zeros((2, 2, 4))
    bY = np.zeros((2, 2, 2))
    theta = theta0
    omega = omega0
    integ = 0.0
    n_pinned = 0
    for i in range(N):
        # ---- stiffness of this step: profile plus law read law_delay steps old
        k = k_base[i]
        if has_law:
            j = i - law_delay
            if j < 0:
                z[0] = theta0
                z[1] = omega0
                z[2] = 0.0
                z[3] = law_signals[0, 0]
                z[4] = law_signals[0, 1]
                z[5] = law_signals[0, 2]
                z[6] = law_signals[0, 3] - theta0
            else:
                z[0] = out_theta[j]
                z[1] = out_omega[j]
                z[2] = out_alpha[j]
                z[3] = law_signals[j, 0]
                z[4] = law_signals[j, 1]
                z[5] = law_signals[j, 2]
                z[6] = law_signals[j, 3] - out_theta[j]
            k += _law_value(law_exps, law_coefs, z)
        if k < k_min or k > k_max or k != k:
            if has_law:
                n_pinned += 1
            if k != k:
                k = k_max
            k = min(max(k, k_min), k_max)
        Bi = B_steps[i]
        f00, f01, f10, f11, g0, g1 = zoh_plant(k, Bi, J, h)
        # ---- powers of F, prefix sums R (within this step), suffix sums H
        P[0, 0] = 1.0
        P[0, 1] = 0.0
        P[0, 2] = 0.0
        P[0, 3] = 1.0
        base = i * S
        for r in range(S):
            P[r + 1, 0] = f00 * P[r, 0] + f01 * P[r, 2]
            P[r + 1, 1] = f00 * P[r, 1] + f01 * P[r, 3]
            P[r + 1, 2] = f10 * P[r, 0] + f11 * P[r, 2]
            P[r + 1, 3] = f10 * P[r, 1] + f11 * P[r, 3]
            d = D_sub[base + r]
            R[r + 1, 0] = f00 * R[r, 0] + f01 * R[r, 1] + g0 * d
            R[r + 1, 1] = f10 * R[r, 0] + f11 * R[r, 1] + g1 * d
        for q in range(S - 1, -1, -1):
            d = D_sub[base + q]
            p = S - 1 - q
            Hh[i, q, 0] = Hh[i, q + 1, 0] + (P[p, 0] * g0 + P[p, 1] * g1) * d
            Hh[i, q, 1] = Hh[i, q + 1, 1] + (P[p, 2] * g0 + P[p, 3] * g1) * d
        Mh[i, 0] = P[S, 0]
        Mh[i, 1] = P[S, 1]
        Mh[i, 2] = P[S, 2]
        Mh[i, 3] = P[S, 3]
        # ---- the window brackets of both channels: for a window starting in
        # step la < i, y = P[r] (T_la Hh[la, qa] + Y_la) + R[r] with T_la = M_{i-1}..M_{la+1}
        # and Y_la = sum_{l=la+1}^{i-1} (M_{i-1}..M_{l+1}) Hh[l, 0]; one backward pass over
        # the steps i-1, i-2, .. builds (T, Y) for every la both channels need this step
        for c in range(2):
            a0 = base - ms[c]
            if a0 < 0:
                a0 = 0
            la_first[c] = a0 // S
        lo_la = min(la_first[0], la_first[1])
        t00 = 1.0
        t01 = 0.0
        t10 = 0.0
        t11 = 1.0
        yy0 = 0.0
        yy1 = 0.0
        la = i - 1
        while True:
            if la < i:
                for c in range(2):
                    for sgm in range(2):
                        if la_first[c] + sgm == la:
                            bT[c, sgm, 0] = t00
                            bT[c, sgm, 1] = t01
                            bT[c, sgm, 2] = t10
                            bT[c, sgm, 3] = t11
                            bY[c, sgm, 0] = yy0
                            bY[c, sgm, 1] = yy1
            if la <= lo_la or la <= 0:
                break
            # (T, Y)_{la-1} = (T_la M_la, Y_la + T_la Hh[la, 0])
            h0 = Hh[la, 0, 0]
            h1 = Hh[la, 0, 1]
            yy0 += t00 * h0 + t01 * h1
            yy1 += t10 * h0 + t11 * h1
            m00 = Mh[la, 0]
            m01 = Mh[la, 1]
            m10 = Mh[la, 2]
            m11 = Mh[la, 3]
            n00 = t00 * m00 + t01 * m10
            n01 = t00 * m01 + t01 * m11
            n10 = t10 * m00 + t11 * m10
            n11 = t10 * m01 + t11 * m11
            t00, t01, t10, t11 = n00, n01, n10, n11
            la -= 1
        for c in range(2):
            a0 = base - ms[c]
            if a0 < 0:
                a0 = 0
            cur_la[c] = a0 // S
            cur_qa[c] = a0 - cur_la[c] * S
        # ---- substeps
        for r in range(S):
            n = base + r
            e0 = 0.0  # fused estimate error (theta, omega)
            e1 = 0.0
            # channels whose window starts before this step share y = P[r] b + R[r]:
            # their weighted brackets are summed first, one product serves them all
            bs0 = 0.0
            bs1 = 0.0
            wsr = 0.0
            for c in range(2):
                m = ms[c]
                if m == 0:
                    continue
                la = cur_la[c]
                qa = cur_qa[c]
                wc = ws[c]
                if la == i:
                    pq = r - qa
                    e0 += wc * (R[r, 0] - (P[pq, 0] * R[qa, 0] + P[pq, 1] * R[qa, 1]))
                    e1 += wc * (R[r, 1] - (P[pq, 2] * R[qa, 0] + P[pq, 3] * R[qa, 1]))
                else:
                    sgm = la - la_first[c]
                    h0 = Hh[la, qa, 0]
                    h1 = Hh[la, qa, 1]
                    bs0 += wc * (bT[c, sgm, 0] * h0 + bT[c, sgm, 1] * h1 + bY[c, sgm, 0])
                    bs1 += wc * (bT[c, sgm, 2] * h0 + bT[c, sgm, 3] * h1 + bY[c, sgm, 1])
                    wsr += wc
                # the window start moves one substep (not before the first sample)
                if n >= m:
                    qa += 1
                    if qa == S:
                        qa = 0
                        la += 1
                    cur_la[c] = la
                    cur_qa[c] = qa
            e0 += P[r, 0] * bs0 + P[r, 1] * bs1 + wsr * R[r, 0]
            e1 += P[r, 2] * bs0 + P[r, 3] * bs1 + wsr * R[r, 1]
            theta_hat = wsum * theta - e0
            omega_hat = wsum * omega - e1
            nr = n - m_v
            ref = target_sub[nr] if nr >= 0 else target_sub[0]
            err = ref - theta_hat
            u = G * (Kp * err + Ki * integ - Kd * omega_hat)
            d = D_sub[n]
            if r == 0:
                out_theta[i] = theta
                out_omega[i] = omega
                out_alpha[i] = (u + d - k * theta - Bi * omega) / J
                out_k[i] = k
                out_u[i] = u
            integ += h * err
            tf = u + d
            nt = f00 * theta + f01 * omega + g0 * tf
            omega = f10 * theta + f11 * omega + g1 * tf
            theta = nt
        if not (abs(out_theta[i]) <= theta_limit):
            fail = i
        elif not (abs(theta) <= theta_limit):
            fail = i + 1  # the next reported sample is out of range
        else:
            continue
        for jj in range(fail, N):
            out_theta[jj] = np.nan
            out_omega[jj] = np.nan
            out_alpha[jj] = np.nan
            out_u[jj] = np.nan
            out_k[jj] = np.nan
        return STATUS_DIVERGED, fail, n_pinned
    return STATUS_OK, -1, n_pinned
