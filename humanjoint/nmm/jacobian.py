"""Exact Jacobian of the simulated angle w.r.t. per-step stiffness and damping (thesis Ch. 4).

For a stiffness profile ``k(i)`` and damping ``B(i)`` held over analysis steps,
:func:`jacobian_kernel` runs the simulator of :mod:`.kernel` and, in the same
pass, forward sensitivities of ``theta(i)`` with respect to every ``k(l)`` and
every damping group (e.g. the 1 s intervals of thesis Eq. 4.15).

How it stays cheap: within an analysis step the closed loop is linear with a
constant substep matrix ``A`` (3 x 3, state theta, omega, PID integral), so a
parameter's effect on the state at the end of step ``i`` is
``sum_r A^(S-1-r) f_r`` with ``f_r`` its forcing at substep ``r``. A past
``k(l)`` forces the step only through the forward-model window sums, which
depend on ``k(l)`` through the per-step transition ``M_l`` and contributions;
those derivatives are contracted with precomputed per-step matrices, so the
local work per (step, parameter) is O(1). The global Jacobian then follows from
``Theta(i+1) = A^S Theta(i) + g(i)`` over the parameters (O(N * P)).

Everything here is exact to round-off (no finite differences); the tests
compare it with central differences of the simulator.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel import STATUS_DIVERGED, STATUS_OK, grid_to_substeps


@njit(cache=True)
def zoh_plant_d(K, B, J, h):
    """:func:`.kernel.zoh_plant` with derivatives w.r.t. K and B.

    Returns ``F (4,), Gam (2,), dF (2, 4), dGam (2, 2)`` where row 0 of the
    derivatives is d/dK and row 1 is d/dB (forward-mode through the same
    scaled Taylor series and squarings).
    """
    F = np.empty(4)
    Gm = np.empty(2)
    dF = np.empty((2, 4))
    dGm = np.empty((2, 2))
    _zoh_plant_d_into(K, B, J, h, F, Gm, dF, dGm, np.empty(4), np.empty((2, 4)), np.empty(4), np.empty((2, 4)),
                      np.empty(4), np.empty((2, 4)), np.empty(4), np.empty(2), np.empty((2, 4)), np.empty((2, 2)))
    return F, Gm, dF, dGm


@njit(cache=True)
def _zoh_plant_d_into(K, B, J, h, F, Gm, dF, dGm, X, dX, T, dT, nT, ndT, nF, nG, ndF, ndG):
    """:func:`zoh_plant_d` into given arrays (the rest are scratch): no allocation per analysis step."""
    a10 = -K / J * h
    a11 = -B / J * h
    norm = max(abs(a10), h + abs(a11))
    s = 0
    while norm > 0.25:
        norm *= 0.5
        s += 1
    sc = 0.5**s
    X[0], X[1], X[2], X[3] = 0.0, h * sc, a10 * sc, a11 * sc
    dX[:, :] = 0.0
    dX[0, 2] = -h * sc / J
    dX[1, 3] = -h * sc / J
    g1 = h * sc / J
    F[0], F[1], F[2], F[3] = 1.0, 0.0, 0.0, 1.0
    T[0], T[1], T[2], T[3] = 1.0, 0.0, 0.0, 1.0
    dF[:, :] = 0.0
    dT[:, :] = 0.0
    Gm[0], Gm[1] = 0.0, g1
    dGm[:, :] = 0.0
    for k in range(1, 17):
        # T_k = T_{k-1} X / k ; dT_k = (dT_{k-1} X + T_{k-1} dX) / k
        nT[0] = (T[0] * X[0] + T[1] * X[2]) / k
        nT[1] = (T[0] * X[1] + T[1] * X[3]) / k
        nT[2] = (T[2] * X[0] + T[3] * X[2]) / k
        nT[3] = (T[2] * X[1] + T[3] * X[3]) / k
        for p in range(2):
            ndT[p, 0] = (dT[p, 0] * X[0] + dT[p, 1] * X[2] + T[0] * dX[p, 0] + T[1] * dX[p, 2]) / k
            ndT[p, 1] = (dT[p, 0] * X[1] + dT[p, 1] * X[3] + T[0] * dX[p, 1] + T[1] * dX[p, 3]) / k
            ndT[p, 2] = (dT[p, 2] * X[0] + dT[p, 3] * X[2] + T[2] * dX[p, 0] + T[3] * dX[p, 2]) / k
            ndT[p, 3] = (dT[p, 2] * X[1] + dT[p, 3] * X[3] + T[2] * dX[p, 1] + T[3] * dX[p, 3]) / k
        T[:] = nT
        dT[:, :] = ndT
        F += T
        dF += dT
        Gm[0] += T[1] * g1 / (k + 1)
        Gm[1] += T[3] * g1 / (k + 1)
        for p in range(2):
            dGm[p, 0] += dT[p, 1] * g1 / (k + 1)
            dGm[p, 1] += dT[p, 3] * g1 / (k + 1)
        # the remaining terms are below double precision (norm <= 1/4 after scaling)
        small = abs(T[0]) + abs(T[1]) + abs(T[2]) + abs(T[3]) < 1e-18
        dsize = 0.0
        dterm = 0.0
        for p in range(2):
            for c in range(4):
                dsize += abs(dF[p, c])
                dterm += abs(dT[p, c])
        if small and dterm < 1e-18 * dsize:
            break
    for _ in range(s):
        nG[0] = F[0] * Gm[0] + F[1] * Gm[1] + Gm[0]
        nG[1] = F[2] * Gm[0] + F[3] * Gm[1] + Gm[1]
        nF[0] = F[0] * F[0] + F[1] * F[2]
        nF[1] = F[0] * F[1] + F[1] * F[3]
        nF[2] = F[2] * F[0] + F[3] * F[2]
        nF[3] = F[2] * F[1] + F[3] * F[3]
        for p in range(2):
            a = dF[p]
            ndG[p, 0] = a[0] * Gm[0] + a[1] * Gm[1] + F[0] * dGm[p, 0] + F[1] * dGm[p, 1] + dGm[p, 0]
            ndG[p, 1] = a[2] * Gm[0] + a[3] * Gm[1] + F[2] * dGm[p, 0] + F[3] * dGm[p, 1] + dGm[p, 1]
            ndF[p, 0] = a[0] * F[0] + a[1] * F[2] + F[0] * a[0] + F[1] * a[2]
            ndF[p, 1] = a[0] * F[1] + a[1] * F[3] + F[0] * a[1] + F[1] * a[3]
            ndF[p, 2] = a[2] * F[0] + a[3] * F[2] + F[2] * a[0] + F[3] * a[2]
            ndF[p, 3] = a[2] * F[1] + a[3] * F[3] + F[2] * a[1] + F[3] * a[3]
        F[:] = nF
        Gm[:] = nG
        dF[:, :] = ndF
        dGm[:, :] = ndG




@njit(cache=True)
def _mm(a, b, out):
    """2x2 (row-major 4-vectors) product out = a b."""
    o0 = a[0] * b[0] + a[1] * b[2]
    o1 = a[0] * b[1] + a[1] * b[3]
    o2 = a[2] * b[0] + a[3] * b[2]
    o3 = a[2] * b[1] + a[3] * b[3]
    out[0] = o0
    out[1] = o1
    out[2] = o2
    out[3] = o3


@njit(cache=True)
def _scatter(Gi, ptr, idx, val, step, offset, v0, v1, v2):
    """Add a step's local forcing (v0, v1, v2) to the columns of its map row ``step``."""
    for e in range(ptr[step], ptr[step + 1]):
        c = offset + idx[e]
        w = val[e]
        Gi[0, c] += w * v0
        Gi[1, c] += w * v1
        Gi[2, c] += w * v2


@njit(cache=True)
def _propagate(Theta, Gi, AS, c0, c1):
    """``Theta[:, c] <- A^S Theta[:, c] + G_i[:, c]`` over the columns [c0, c1), clearing G_i there."""
    for c in range(c0, c1):
        t0 = Theta[0, c]
        t1 = Theta[1, c]
        t2 = Theta[2, c]
        Theta[0, c] = AS[0, 0] * t0 + AS[0, 1] * t1 + AS[0, 2] * t2 + Gi[0, c]
        Theta[1, c] = AS[1, 0] * t0 + AS[1, 1] * t1 + AS[1, 2] * t2 + Gi[1, c]
        Theta[2, c] = AS[2, 0] * t0 + AS[2, 1] * t1 + AS[2, 2] * t2 + Gi[2, c]
        Gi[0, c] = 0.0
        Gi[1, c] = 0.0
        Gi[2, c] = 0.0


@njit(cache=True)
def jacobian_kernel(
    D_sub,
    target_sub,
    S,
    k_steps,
    B_steps,
    B_group,
    n_steps,
    k_ptr,
    k_idx,
    k_val,
    nk,
    g_col0,
    g_col1,
    w_ptr,
    w_idx,
    w_val,
    nw,
    act_k,
    act_g,
    act_w,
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
    theta_limit,
    out_theta,
    out_jac,
):
    """Simulate ``n_steps`` analysis steps and the Jacobian of theta.

    Parameters
    ----------
    D_sub, target_sub : ndarray, shape (>= n_steps*S,)
        Plant torque [N m] and target [rad] per simulation step.
    k_steps, B_steps : ndarray, shape (>= n_steps,)
        Stiffness [N m/rad] and damping [N m s/rad] per analysis step.
    B_group : ndarray of int, shape (>= n_steps,)
        Damping parameter (group) each step's B belongs to.
    k_ptr, k_idx, k_val, nk : CSR map (rows: steps) and its number of columns
        The stiffness columns: ``k(l) = sum_e k_val[e] c[k_idx[e]]`` over
        ``e in [k_ptr[l], k_ptr[l+1])`` -- one column per step for the identity,
        a spline's coefficients for a basis; a step without entries is held.
    g_col0, g_col1 : int
        Damping groups that get a column: ``g in [g_col0, g_col1)``.
    w_ptr, w_idx, w_val, nw : CSR map and its number of columns
        The same for a torque [N m] added to ``D_sub`` over the substeps of
        step l (a torque the forward model does not know, like D).
    act_k, act_g, act_w : ndarray of int, shape (>= n_steps,)
        Columns of each block that steps ``<= i`` can have touched (the columns
        are causal): only those are propagated.
    out_theta : ndarray, shape (n_steps + 1,)
        theta at the analysis times t_0 .. t_{n_steps}.
    out_jac : ndarray, shape (n_steps + 1, nk + ng + nw)
        d theta(i) / d parameter: stiffness columns first, then damping groups,
        then plant torques.

    Returns
    -------
    status, fail_step : int
    """
    ng = g_col1 - g_col0
    P = nk + ng + nw
    has_w = nw > 0
    wsum = w_p + w_v
    ms = np.array([m_p, m_v])
    ws = np.array([w_p, w_v])
    N = n_steps
    # per-step history and derivatives (index 0 d/dK, 1 d/dB)
    Mh = np.empty((N, 4))
    dMh = np.empty((N, 2, 4))
    Hh = np.zeros((N, S + 1, 2))
    dHh = np.zeros((N, 2, S + 1, 2))
    Pw = np.empty((S + 1, 4))
    dPw = np.empty((2, S + 1, 4))
    R = np.zeros((S + 1, 2))
    dR = np.zeros((2, S + 1, 2))
    # the same sums for a unit torque over the step (torque columns): prefix
    # sums of the current step and suffix sums of every step
    Rone = np.zeros((S + 1, 2))
    Hone = np.zeros((N if has_w else 1, S + 1, 2))
    Theta = np.zeros((3, P))
    Gi = np.zeros((3, P))
    # closed-loop substep quantities
    A = np.empty((3, 3))
    Wr = np.empty((S, 3, 3))  # A^(S-1-r)
    U = np.empty((S, 3, 2))  # W_r E P_i[r]
    xs = np.empty((S, 2))
    us = np.empty(S)
    es = np.empty((S, 2))
    ybr = np.empty((2, S, 2))  # bracket per channel and substep (NaN-free only if la < i)
    la_of = np.empty((2, S), dtype=np.int64)
    qa_of = np.empty((2, S), dtype=np.int64)
    # scratch for window products
    L = N + 1
    Pre = np.empty((L, 4))
    Suf = np.empty((L, 4))
    Yp = np.empty((L, 2))
    tmp = np.empty(4)
    tmp2 = np.empty(4)
    val3 = np.empty(3)
    cached = np.full(2, -1)
    cT = np.zeros((2, 4))
    cY = np.zeros((2, 2))
    X = np.zeros((3, 2, 2))
    Us = np.zeros((3, 2))
    tt = np.empty(4)
    AS = np.empty((3, 3))
    F = np.empty(4)
    Gm = np.empty(2)
    dF = np.empty((2, 4))
    dGm = np.empty((2, 2))
    zX, zdX, zT, zdT = np.empty(4), np.empty((2, 4)), np.empty(4), np.empty((2, 4))
    znT, zndT, znF, znG = np.empty(4), np.empty((2, 4)), np.empty(4), np.empty(2)
    zndF, zndG = np.empty((2, 4)), np.empty((2, 2))
    theta = theta0
    omega = omega0
    integ = 0.0
    for i in range(N):
        k = k_steps[i]
        Bi = B_steps[i]
        _zoh_plant_d_into(k, Bi, J, h, F, Gm, dF, dGm, zX, zdX, zT, zdT, znT, zndT, znF, znG, zndF, zndG)
        f00, f01, f10, f11 = F[0], F[1], F[2], F[3]
        g0, g1 = Gm[0], Gm[1]
        base = i * S
        # powers, prefix sums R, suffix sums H and their derivatives
        Pw[0, 0] = 1.0
        Pw[0, 1] = 0.0
        Pw[0, 2] = 0.0
        Pw[0, 3] = 1.0
        for p in range(2):
            for c in range(4):
                dPw[p, 0, c] = 0.0
            dR[p, 0, 0] = 0.0
            dR[p, 0, 1] = 0.0
        for r in range(S):
            _mm(F, Pw[r], Pw[r + 1])
            d = D_sub[base + r]
            R[r + 1, 0] = f00 * R[r, 0] + f01 * R[r, 1] + g0 * d
            R[r + 1, 1] = f10 * R[r, 0] + f11 * R[r, 1] + g1 * d
            if has_w:
                Rone[r + 1, 0] = f00 * Rone[r, 0] + f01 * Rone[r, 1] + g0
                Rone[r + 1, 1] = f10 * Rone[r, 0] + f11 * Rone[r, 1] + g1
            for p in range(2):
                _mm(dF[p], Pw[r], tmp)
                _mm(F, dPw[p, r], tmp2)
                for c in range(4):
                    dPw[p, r + 1, c] = tmp[c] + tmp2[c]
                a = dF[p]
                dR[p, r + 1, 0] = a[0] * R[r, 0] + a[1] * R[r, 1] + f00 * dR[p, r, 0] + f01 * dR[p, r, 1] + dGm[p, 0] * d
                dR[p, r + 1, 1] = a[2] * R[r, 0] + a[3] * R[r, 1] + f10 * dR[p, r, 0] + f11 * dR[p, r, 1] + dGm[p, 1] * d
        for q in range(S - 1, -1, -1):
            d = D_sub[base + q]
            pp = S - 1 - q
            Hh[i, q, 0] = Hh[i, q + 1, 0] + (Pw[pp, 0] * g0 + Pw[pp, 1] * g1) * d
            Hh[i, q, 1] = Hh[i, q + 1, 1] + (Pw[pp, 2] * g0 + Pw[pp, 3] * g1) * d
            if has_w:
                Hone[i, q, 0] = Hone[i, q + 1, 0] + Pw[pp, 0] * g0 + Pw[pp, 1] * g1
                Hone[i, q, 1] = Hone[i, q + 1, 1] + Pw[pp, 2] * g0 + Pw[pp, 3] * g1
            for p in range(2):
                dHh[i, p, q, 0] = dHh[i, p, q + 1, 0] + (
                    dPw[p, pp, 0] * g0 + dPw[p, pp, 1] * g1 + Pw[pp, 0] * dGm[p, 0] + Pw[pp, 1] * dGm[p, 1]) * d
                dHh[i, p, q, 1] = dHh[i, p, q + 1, 1] + (
                    dPw[p, pp, 2] * g0 + dPw[p, pp, 3] * g1 + Pw[pp, 2] * dGm[p, 0] + Pw[pp, 3] * dGm[p, 1]) * d
        for c in range(4):
            Mh[i, c] = Pw[S, c]
            dMh[i, 0, c] = dPw[0, S, c]
            dMh[i, 1, c] = dPw[1, S, c]
        # closed-loop substep matrix A and E (d q' / d e)
        du_th = -G * Kp * wsum
        du_om = -G * Kd * wsum
        du_I = G * Ki
        A[0, 0] = f00 + g0 * du_th
        A[0, 1] = f01 + g0 * du_om
        A[0, 2] = g0 * du_I
        A[1, 0] = f10 + g1 * du_th
        A[1, 1] = f11 + g1 * du_om
        A[1, 2] = g1 * du_I
        A[2, 0] = -h * wsum
        A[2, 1] = 0.0
        A[2, 2] = 1.0
        e00 = g0 * G * Kp
        e01 = g0 * G * Kd
        e10 = g1 * G * Kp
        e11 = g1 * G * Kd
        e20 = h
        # W_r = A^(S-1-r), backwards
        for a_ in range(3):
            for b_ in range(3):
                Wr[S - 1, a_, b_] = 1.0 if a_ == b_ else 0.0
        for r in range(S - 2, -1, -1):
            for a_ in range(3):
                for b_ in range(3):
                    Wr[r, a_, b_] = Wr[r + 1, a_, 0] * A[0, b_] + Wr[r + 1, a_, 1] * A[1, b_] + Wr[r + 1, a_, 2] * A[2, b_]
        # U_r = W_r E P_i[r]  (3x2)
        for r in range(S):
            for a_ in range(3):
                we0 = Wr[r, a_, 0] * e00 + Wr[r, a_, 1] * e10 + Wr[r, a_, 2] * e20
                we1 = Wr[r, a_, 0] * e01 + Wr[r, a_, 1] * e11
                U[r, a_, 0] = we0 * Pw[r, 0] + we1 * Pw[r, 2]
                U[r, a_, 1] = we0 * Pw[r, 1] + we1 * Pw[r, 3]
        # ---- forward substeps: estimate errors and state
        for c in range(2):
            for r in range(S):
                ybr[c, r, 0] = 0.0
                ybr[c, r, 1] = 0.0
        cached[0] = -1
        cached[1] = -1
        out_theta[i] = theta
        if i > 0:
            for c in range(act_k[i - 1]):
                out_jac[i, c] = Theta[0, c]
            for c in range(nk, nk + act_g[i - 1]):
                out_jac[i, c] = Theta[0, c]
            for c in range(nk + ng, nk + ng + act_w[i - 1]):
                out_jac[i, c] = Theta[0, c]
        for r in range(S):
            n = base + r
            e0 = 0.0
            e1 = 0.0
            for c in range(2):
                m = ms[c]
                la_of[c, r] = -1
                if m == 0:
                    continue
                a = n - m
                if a < 0:
                    a = 0
                la = a // S
                qa = a - la * S
                la_of[c, r] = la
                qa_of[c, r] = qa
                if la == i:
                    pq = r - qa
                    y0 = R[r, 0] - (Pw[pq, 0] * R[qa, 0] + Pw[pq, 1] * R[qa, 1])
                    y1 = R[r, 1] - (Pw[pq, 2] * R[qa, 0] + Pw[pq, 3] * R[qa, 1])
                else:
                    if cached[c] != la:
                        t00, t01, t10, t11 = 1.0, 0.0, 0.0, 1.0
                        yy0 = 0.0
                        yy1 = 0.0
                        for ls in range(la + 1, i):
                            m00, m01, m10, m11 = Mh[ls, 0], Mh[ls, 1], Mh[ls, 2], Mh[ls, 3]
                            n0 = m00 * yy0 + m01 * yy1 + Hh[ls, 0, 0]
                            yy1 = m10 * yy0 + m11 * yy1 + Hh[ls, 0, 1]
                            yy0 = n0
                            n00 = m00 * t00 + m01 * t10
                            n01 = m00 * t01 + m01 * t11
                            n10 = m10 * t00 + m11 * t10
                            n11 = m10 * t01 + m11 * t11
                            t00, t01, t10, t11 = n00, n01, n10, n11
                        cached[c] = la
                        cT[c, 0], cT[c, 1], cT[c, 2], cT[c, 3] = t00, t01, t10, t11
                        cY[c, 0], cY[c, 1] = yy0, yy1
                    hh0 = Hh[la, qa, 0]
                    hh1 = Hh[la, qa, 1]
                    b0 = cT[c, 0] * hh0 + cT[c, 1] * hh1 + cY[c, 0]
                    b1 = cT[c, 2] * hh0 + cT[c, 3] * hh1 + cY[c, 1]
                    ybr[c, r, 0] = b0
                    ybr[c, r, 1] = b1
                    y0 = Pw[r, 0] * b0 + Pw[r, 1] * b1 + R[r, 0]
                    y1 = Pw[r, 2] * b0 + Pw[r, 3] * b1 + R[r, 1]
                e0 += ws[c] * y0
                e1 += ws[c] * y1
            theta_hat = wsum * theta - e0
            omega_hat = wsum * omega - e1
            nr = n - m_v
            ref = target_sub[nr] if nr >= 0 else target_sub[0]
            err = ref - theta_hat
            u = G * (Kp * err + Ki * integ - Kd * omega_hat)
            xs[r, 0] = theta
            xs[r, 1] = omega
            us[r] = u
            es[r, 0] = e0
            es[r, 1] = e1
            integ += h * err
            tf = u + D_sub[n]
            nt = f00 * theta + f01 * omega + g0 * tf
            omega = f10 * theta + f11 * omega + g1 * tf
            theta = nt
        if not (abs(theta) <= theta_limit):
            out_theta[i + 1] = np.nan
            return STATUS_DIVERGED, i + 1
        # ---- local forcing g_i over the parameter columns (Gi is zeroed as it is propagated)
        # (a) the current step's k_i and B_i: plant matrices and current-step window parts
        cur_k = k_ptr[i + 1] > k_ptr[i]
        gi = B_group[i]
        cur_g = g_col0 <= gi < g_col1
        if cur_k or cur_g:
            for p in range(2):
                if p == 0 and not cur_k:
                    continue
                if p == 1 and not cur_g:
                    continue
                acc0 = 0.0
                acc1 = 0.0
                acc2 = 0.0
                a = dF[p]
                for r in range(S):
                    # d e_r / d p through the current step's powers and prefix sums
                    de0 = 0.0
                    de1 = 0.0
                    for c in range(2):
                        la = la_of[c, r]
                        if la < 0:
                            continue
                        if la == i:
                            qa = qa_of[c, r]
                            pq = r - qa
                            dy0 = dR[p, r, 0] - (dPw[p, pq, 0] * R[qa, 0] + dPw[p, pq, 1] * R[qa, 1]
                                                 + Pw[pq, 0] * dR[p, qa, 0] + Pw[pq, 1] * dR[p, qa, 1])
                            dy1 = dR[p, r, 1] - (dPw[p, pq, 2] * R[qa, 0] + dPw[p, pq, 3] * R[qa, 1]
                                                 + Pw[pq, 2] * dR[p, qa, 0] + Pw[pq, 3] * dR[p, qa, 1])
                        else:
                            b0 = ybr[c, r, 0]
                            b1 = ybr[c, r, 1]
                            dy0 = dPw[p, r, 0] * b0 + dPw[p, r, 1] * b1 + dR[p, r, 0]
                            dy1 = dPw[p, r, 2] * b0 + dPw[p, r, 3] * b1 + dR[p, r, 1]
                        de0 += ws[c] * dy0
                        de1 += ws[c] * dy1
                    tf = us[r] + D_sub[base + r]
                    fx0 = a[0] * xs[r, 0] + a[1] * xs[r, 1] + dGm[p, 0] * tf + e00 * de0 + e01 * de1
                    fx1 = a[2] * xs[r, 0] + a[3] * xs[r, 1] + dGm[p, 1] * tf + e10 * de0 + e11 * de1
                    fx2 = e20 * de0
                    # also: d(u)/dp enters through dGam only via tf above; A-part handled by Theta
                    n0 = A[0, 0] * acc0 + A[0, 1] * acc1 + A[0, 2] * acc2 + fx0
                    n1 = A[1, 0] * acc0 + A[1, 1] * acc1 + A[1, 2] * acc2 + fx1
                    n2 = A[2, 0] * acc0 + A[2, 1] * acc1 + A[2, 2] * acc2 + fx2
                    acc0, acc1, acc2 = n0, n1, n2
                if p == 0:
                    _scatter(Gi, k_ptr, k_idx, k_val, i, 0, acc0, acc1, acc2)
                else:
                    col = nk + gi - g_col0
                    Gi[0, col] += acc0
                    Gi[1, col] += acc1
                    Gi[2, col] += acc2
        # (a') a torque on the current step: directly on the plant (Gam per
        # substep) and through the current step's prefix sums of the windows
        if has_w and w_ptr[i + 1] > w_ptr[i]:
            acc0 = 0.0
            acc1 = 0.0
            acc2 = 0.0
            for r in range(S):
                de0 = 0.0
                de1 = 0.0
                for c in range(2):
                    la = la_of[c, r]
                    if la < 0:
                        continue
                    if la == i:
                        qa = qa_of[c, r]
                        pq = r - qa
                        dy0 = Rone[r, 0] - (Pw[pq, 0] * Rone[qa, 0] + Pw[pq, 1] * Rone[qa, 1])
                        dy1 = Rone[r, 1] - (Pw[pq, 2] * Rone[qa, 0] + Pw[pq, 3] * Rone[qa, 1])
                    else:
                        dy0 = Rone[r, 0]
                        dy1 = Rone[r, 1]
                    de0 += ws[c] * dy0
                    de1 += ws[c] * dy1
                fx0 = g0 + e00 * de0 + e01 * de1
                fx1 = g1 + e10 * de0 + e11 * de1
                fx2 = e20 * de0
                n0 = A[0, 0] * acc0 + A[0, 1] * acc1 + A[0, 2] * acc2 + fx0
                n1 = A[1, 0] * acc0 + A[1, 1] * acc1 + A[1, 2] * acc2 + fx1
                n2 = A[2, 0] * acc0 + A[2, 1] * acc1 + A[2, 2] * acc2 + fx2
                acc0, acc1, acc2 = n0, n1, n2
            _scatter(Gi, w_ptr, w_idx, w_val, i, nk + ng, acc0, acc1, acc2)
        # (b) past steps inside the windows: through M_l, c_l and H_la
        for c in range(2):
            r = 0
            while r < S:
                la = la_of[c, r]
                if la < 0 or la == i:
                    r += 1
                    continue
                r1 = r
                while r1 < S and la_of[c, r1] == la:
                    r1 += 1
                # segment [r, r1) shares the window-start step la
                lo = la + 1
                # prefix products Pre_l = M_{l-1}..M_{la+1}, partial Horner Y^(l-1)
                # and suffix products Suf_l = M_{i-1}..M_{l+1}, for l in [lo, i)
                Pre[lo, 0], Pre[lo, 1], Pre[lo, 2], Pre[lo, 3] = 1.0, 0.0, 0.0, 1.0
                Yp[lo, 0] = 0.0
                Yp[lo, 1] = 0.0
                for ls in range(lo, i - 1):
                    _mm(Mh[ls], Pre[ls], Pre[ls + 1])
                    Yp[ls + 1, 0] = Mh[ls, 0] * Yp[ls, 0] + Mh[ls, 1] * Yp[ls, 1] + Hh[ls, 0, 0]
                    Yp[ls + 1, 1] = Mh[ls, 2] * Yp[ls, 0] + Mh[ls, 3] * Yp[ls, 1] + Hh[ls, 0, 1]
                if i - 1 >= lo:
                    Suf[i - 1, 0], Suf[i - 1, 1], Suf[i - 1, 2], Suf[i - 1, 3] = 1.0, 0.0, 0.0, 1.0
                    for ls in range(i - 2, lo - 1, -1):
                        _mm(Suf[ls + 1], Mh[ls + 1], Suf[ls])
                # T_la = M_{i-1}..M_{la+1} = Suf_lo M_lo (the identity when the window starts in step i-1)
                if i - 1 >= lo:
                    _mm(Suf[lo], Mh[lo], tt)
                else:
                    tt[0], tt[1], tt[2], tt[3] = 1.0, 0.0, 0.0, 1.0
                # X[a, b, d] = sum_r U_r[a, b] h_r[d];  Usum = sum_r U_r
                X[:, :, :] = 0.0
                Us[:, :] = 0.0
                for rr in range(r, r1):
                    qa = qa_of[c, rr]
                    h0 = Hh[la, qa, 0]
                    h1 = Hh[la, qa, 1]
                    for a_ in range(3):
                        for b_ in range(2):
                            u_ = U[rr, a_, b_]
                            X[a_, b_, 0] += u_ * h0
                            X[a_, b_, 1] += u_ * h1
                            Us[a_, b_] += u_
                wc = ws[c]
                for p in range(2):
                    # l in (la, i): d bracket_r = Suf_l dM_l (Pre_l h_r + Y^(l-1)) + Suf_l dc_l
                    for ls in range(lo, i):
                        if p == 0:
                            if k_ptr[ls + 1] == k_ptr[ls]:
                                continue
                            col = -1
                        else:
                            gl = B_group[ls]
                            if not (g_col0 <= gl < g_col1):
                                continue
                            col = nk + gl - g_col0
                        _mm(dMh[ls, p], Pre[ls], tmp)
                        _mm(Suf[ls], tmp, tmp2)  # Q_l = Suf dM Pre
                        dm = dMh[ls, p]
                        v0 = dm[0] * Yp[ls, 0] + dm[1] * Yp[ls, 1] + dHh[ls, p, 0, 0]
                        v1 = dm[2] * Yp[ls, 0] + dm[3] * Yp[ls, 1] + dHh[ls, p, 0, 1]
                        s = Suf[ls]
                        vv0 = s[0] * v0 + s[1] * v1
                        vv1 = s[2] * v0 + s[3] * v1
                        for a_ in range(3):
                            val3[a_] = wc * (X[a_, 0, 0] * tmp2[0] + X[a_, 0, 1] * tmp2[1] + X[a_, 1, 0] * tmp2[2]
                                             + X[a_, 1, 1] * tmp2[3] + Us[a_, 0] * vv0 + Us[a_, 1] * vv1)
                        if col < 0:
                            _scatter(Gi, k_ptr, k_idx, k_val, ls, 0, val3[0], val3[1], val3[2])
                        else:
                            for a_ in range(3):
                                Gi[a_, col] += val3[a_]
                    # l = la: d bracket_r = T dH_la[qa_r]
                    if p == 0:
                        ok = k_ptr[la + 1] > k_ptr[la]
                        col = -1
                    else:
                        gl = B_group[la]
                        ok = g_col0 <= gl < g_col1
                        col = nk + gl - g_col0
                    if ok:
                        val3[0] = val3[1] = val3[2] = 0.0
                        for rr in range(r, r1):
                            qa = qa_of[c, rr]
                            dh0 = dHh[la, p, qa, 0]
                            dh1 = dHh[la, p, qa, 1]
                            b0 = tt[0] * dh0 + tt[1] * dh1
                            b1 = tt[2] * dh0 + tt[3] * dh1
                            for a_ in range(3):
                                val3[a_] += wc * (U[rr, a_, 0] * b0 + U[rr, a_, 1] * b1)
                        if col < 0:
                            _scatter(Gi, k_ptr, k_idx, k_val, la, 0, val3[0], val3[1], val3[2])
                        else:
                            for a_ in range(3):
                                Gi[a_, col] += val3[a_]
                if has_w:
                    # a torque on step l in (la, i) enters the bracket through
                    # Suf_l times that step's whole-step sum; on l = la through
                    # T times its suffix sum from substep qa_r
                    for ls in range(lo, i):
                        if w_ptr[ls + 1] == w_ptr[ls]:
                            continue
                        s = Suf[ls]
                        vv0 = s[0] * Hone[ls, 0, 0] + s[1] * Hone[ls, 0, 1]
                        vv1 = s[2] * Hone[ls, 0, 0] + s[3] * Hone[ls, 0, 1]
                        _scatter(Gi, w_ptr, w_idx, w_val, ls, nk + ng, wc * (Us[0, 0] * vv0 + Us[0, 1] * vv1),
                                 wc * (Us[1, 0] * vv0 + Us[1, 1] * vv1), wc * (Us[2, 0] * vv0 + Us[2, 1] * vv1))
                    if w_ptr[la + 1] > w_ptr[la]:
                        val3[0] = val3[1] = val3[2] = 0.0
                        for rr in range(r, r1):
                            qa = qa_of[c, rr]
                            dh0 = Hone[la, qa, 0]
                            dh1 = Hone[la, qa, 1]
                            b0 = tt[0] * dh0 + tt[1] * dh1
                            b1 = tt[2] * dh0 + tt[3] * dh1
                            for a_ in range(3):
                                val3[a_] += wc * (U[rr, a_, 0] * b0 + U[rr, a_, 1] * b1)
                        _scatter(Gi, w_ptr, w_idx, w_val, la, nk + ng, val3[0], val3[1], val3[2])
                r = r1
        # ---- propagate: Theta <- A^S Theta + G_i ; A^S = W_0 A
        for a_ in range(3):
            for b_ in range(3):
                AS[a_, b_] = Wr[0, a_, 0] * A[0, b_] + Wr[0, a_, 1] * A[1, b_] + Wr[0, a_, 2] * A[2, b_]
        _propagate(Theta, Gi, AS, 0, act_k[i])
        _propagate(Theta, Gi, AS, nk, nk + act_g[i])
        _propagate(Theta, Gi, AS, nk + ng, nk + ng + act_w[i])
    out_theta[N] = theta
    if N > 0:
        for c in range(act_k[N - 1]):
            out_jac[N, c] = Theta[0, c]
        for c in range(nk, nk + act_g[N - 1]):
            out_jac[N, c] = Theta[0, c]
        for c in range(nk + ng, nk + ng + act_w[N - 1]):
            out_jac[N, c] = Theta[0, c]
    return STATUS_OK, -1


def simulate_jacobian(params, disturbance, target, stiffness, damping, groups, *, dt: float = 0.02,
                      h: float = 0.001, theta0: float = 0.0, n_steps: int | None = None,
                      k_cols: tuple[int, int] | None = None, g_cols: tuple[int, int] | None = None,
                      w_cols: tuple[int, int] = (0, 0), torque=None, k_basis=None, w_basis=None,
                      theta_limit: float = np.pi):
    """theta on the analysis grid and its Jacobian w.r.t. stiffness, damping groups and plant torque.

    Parameters
    ----------
    params : NMMParams
    disturbance, target : ndarray, shape (N,)
        Torque [N m] and target [rad] on the analysis grid (linear / held
        between samples, as :func:`humanjoint.nmm.simulate`).
    stiffness, damping : ndarray, shape (N,)
        k(i) [N m/rad] and B(i) [N m s/rad] per analysis step.
    groups : ndarray of int, shape (N,)
        Damping parameter index of each step (``i // 50`` for 1 s intervals).
    n_steps : int, optional
        Simulate only the first ``n_steps`` steps (default N).
    k_cols, g_cols : (int, int), optional
        Half-open ranges of stiffness steps and damping groups that get columns.
    w_cols : (int, int), optional
        Half-open range of steps whose plant torque gets a column (none by default).
    torque : ndarray, shape (N,), optional
        Torque [N m] added to the plant's over each analysis step (held), unknown
        to the forward model like D: the unknown-torque term of a profile's noise
        model (:mod:`humanjoint.paradigms.nmm.penalized`).
    k_basis, w_basis : sparse matrix, shape (N, m), optional
        Columns for the coefficients of a basis instead of one per step
        (``k_cols`` / ``w_cols`` then ignored): the Jacobian w.r.t. ``c`` of
        ``k = k_basis @ c`` (added to ``stiffness``'s derivative direction), computed
        in the same pass, which costs what its columns cost.

    Returns
    -------
    theta : ndarray, shape (n_steps + 1,)
        theta(t_0) .. theta(t_{n_steps}) [rad].
    jac : ndarray, shape (n_steps + 1, n_k + n_g + n_w)
        d theta / d (stiffness columns), then d theta / d B_g for g in
        ``g_cols``, then d theta / d (torque columns).
    status : int
        STATUS_OK or STATUS_DIVERGED.
    """
    from .simulator import substeps_per_step

    if k_basis is None and w_basis is None and not any(b > a for a, b in (k_cols or (0, 1), g_cols or (0, 1), w_cols)):
        return simulate_theta(params, disturbance, target, stiffness, damping, dt=dt, h=h, theta0=theta0,
                              n_steps=n_steps, torque=torque, theta_limit=theta_limit)
    D = np.asarray(disturbance, dtype=float)
    N = D.size
    n_steps = N if n_steps is None else int(n_steps)
    S = substeps_per_step(dt, h)
    D_sub = grid_to_substeps(D, float(dt), n_steps, S, float(h))
    if torque is not None:
        D_sub += np.repeat(np.asarray(torque, dtype=float)[:n_steps], S)
    tgt = np.zeros(N) if target is None else np.asarray(target, dtype=float)
    target_sub = tgt[np.minimum(np.arange(n_steps * S) // S, N - 1)]
    groups = np.ascontiguousarray(groups, dtype=np.int64)
    k_map = _column_map(k_basis, (0, n_steps) if k_cols is None else k_cols, n_steps)
    w_map = _column_map(w_basis, w_cols, n_steps)
    g0, g1 = (0, int(groups[:n_steps].max()) + 1) if g_cols is None else g_cols
    ng = g1 - g0
    act_g = np.clip(np.maximum.accumulate(groups[:max(n_steps, 1)]) - g0 + 1, 0, ng).astype(np.int64)
    out_theta = np.empty(n_steps + 1)
    out_jac = np.zeros((n_steps + 1, k_map[3] + ng + w_map[3]))
    status, _ = jacobian_kernel(
        D_sub, target_sub, S, np.ascontiguousarray(stiffness, dtype=float), np.ascontiguousarray(damping, dtype=float),
        groups, n_steps, *k_map[:4], g0, g1, *w_map[:4], k_map[4], act_g, w_map[4], params.J, params.Kp, params.Ki,
        params.Kd, params.G, params.w_p, params.w_v,
        int(round(params.tau_p / h)), int(round(params.tau_v / h)), h, float(theta0), 0.0, float(theta_limit),
        out_theta, out_jac,
    )
    return out_theta, out_jac, status


def _column_map(basis, cols: tuple[int, int], n_steps: int):
    """CSR ``(ptr, idx, val, n_columns, active)`` over the steps ``0 .. n_steps-1`` of a basis or of the
    identity on the steps ``cols``; ``active[i]``: columns that steps ``<= i`` touch (1 + the largest index)."""
    from scipy import sparse

    rows = max(n_steps, 1)
    if basis is None:
        c0, c1 = cols
        n = max(c1 - c0, 0)
        steps = np.arange(rows)
        inside = (steps >= c0) & (steps < c1)
        ptr = np.concatenate([[0], np.cumsum(inside)]).astype(np.int64)
        idx = (steps[inside] - c0).astype(np.int64)
        val = np.ones(idx.size)
    else:
        B = sparse.csr_matrix(basis)
        n = B.shape[1]
        B = B[:rows] if B.shape[0] >= rows else sparse.vstack([B, sparse.csr_matrix((rows - B.shape[0], n))]).tocsr()
        B.sort_indices()
        ptr = B.indptr.astype(np.int64)
        idx = B.indices.astype(np.int64)
        val = B.data.astype(float)
    top = np.full(rows, -1, dtype=np.int64)
    has = np.diff(ptr) > 0
    if idx.size:
        last = np.where(has, idx[np.maximum(ptr[1:] - 1, 0)], -1)
        top = np.maximum.accumulate(last)
    active = (top + 1).astype(np.int64)
    return ptr, idx, val, int(n), active


def simulate_theta(params, disturbance, target, stiffness, damping, *, dt: float = 0.02, h: float = 0.001,
                   theta0: float = 0.0, n_steps: int | None = None, torque=None, theta_limit: float = np.pi):
    """theta(t_0) .. theta(t_{n_steps}) as :func:`simulate_jacobian` without columns, by the plain simulator kernel.

    Returns ``(theta, empty jacobian, status)``; the same inputs on the simulation
    step (torque interpolated, target held, ``torque`` added per step) and the
    same discretization, so the angles agree to round-off.
    """
    from .kernel import simulate_kernel
    from .simulator import substeps_per_step

    D = np.asarray(disturbance, dtype=float)
    N = D.size
    n_steps = N if n_steps is None else int(n_steps)
    S = substeps_per_step(dt, h)
    n_out = n_steps + 1  # the kernel reports theta at the start of each step: one step more
    D_sub = grid_to_substeps(D, float(dt), n_out, S, float(h))
    if torque is not None:
        w = np.asarray(torque, dtype=float)
        D_sub += np.repeat(np.concatenate([w[:n_steps], np.zeros(max(n_out - min(n_steps, w.size), 0))])[:n_out], S)
    tgt = np.zeros(N) if target is None else np.asarray(target, dtype=float)
    target_sub = np.ascontiguousarray(tgt[np.minimum(np.arange(n_out * S) // S, N - 1)])
    k = np.zeros(n_out)
    B = np.zeros(n_out)
    ks = np.asarray(stiffness, dtype=float)
    Bs = np.asarray(damping, dtype=float)
    k[:n_steps], B[:n_steps] = ks[:n_steps], Bs[:n_steps]
    k[n_steps:], B[n_steps:] = ks[min(n_steps, ks.size - 1)], Bs[min(n_steps, Bs.size - 1)]
    out = [np.empty(n_out) for _ in range(5)]
    status, fail, _ = simulate_kernel(
        D_sub, target_sub, S, k, B, np.zeros((0, 7), dtype=np.int64), np.zeros(0), np.zeros((n_out, 4)), 1, S,
        params.J, params.Kp, params.Ki, params.Kd, params.G, params.w_p, params.w_v,
        int(round(params.tau_p / h)), int(round(params.tau_v / h)), h, float(theta0), 0.0, -np.inf, np.inf,
        float(theta_limit), *out,
    )
    return out[0], np.zeros((n_out, 0)), status
