"""The impedance paradigm's numba kernels: loops that give the bits of the library calls they stand for, faster
(docs/methods/position.md, "Speed"; compiled by rule ``kernels`` as group ``impedance``).

:func:`pttrs_rows` -- the many right-hand sides of the window solve
(:func:`humanjoint.paradigms.impedance.banded.solve_window`) through
LAPACK's tridiagonal ``L D L'`` factor. A whole-trial window of the ``full``
method solves ``A Z = [p y, C]`` for one column per damping interval (150
on a 150 s trial) at every weight the discrepancy principle tries. LAPACK's
``pttrs`` runs down one column at a time, and each step of its two
recurrences waits for the one before, so it is bound by the latency of a
multiply and a subtract; :func:`pttrs_rows` does the same arithmetic, in the
same order for every column, one row of a block of columns at a time, so
that the columns' independent steps overlap: ``pttrs``'s result to the bit
in about a third of the time.

:func:`fold_grams` and :func:`fold_residuals` -- the held-out fits of the
background's knot choice (:func:`humanjoint.paradigms.impedance.background.choose_knots`):
``X'X`` and ``X'y`` of a sparse design over all rows and over each fold's, in
one pass, and a fold's residual. A sparse product sums each entry over the
rows in their order, as these loops do, so the sums are scipy.sparse's to the
bit, without its conversions, its count of the product's entries and the
copies of each fold's rows.

:func:`biquad_columns` -- the reflex pathway's second-order low-pass
(:mod:`humanjoint.paradigms.impedance.reflex`), run at every step of the pathway's fit.

:func:`takahashi_diagonal` -- the band's ``diag(A^-1)`` from the banded Cholesky factor, a recursion over the
window's steps that ran as a Python loop.

``tests/position/test_impedance.py`` and ``tests/position/test_background.py`` check the bits.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: Columns solved together: enough independent recurrences to overlap, few enough streams through memory for the
#: cache's prefetch (a Fortran array's columns lie a whole column apart).
BLOCK = 8


@njit(cache=True)
def pttrs_rows(d: np.ndarray, e: np.ndarray, B: np.ndarray) -> None:
    """Overwrite ``B`` (n, r) with ``A^-1 B``, ``A = L diag(d) L'`` from LAPACK's ``pttrf`` (``L`` unit lower
    bidiagonal with subdiagonal ``e``): ``pttrs``'s two recurrences, in its operation order, row by row through
    :data:`BLOCK` columns at a time. Needs n >= 2 (a 1 x 1 system is left untouched: ``pttrs`` multiplies it by
    ``1/d``)."""
    n, r = B.shape
    if n < 2:
        return
    for j0 in range(0, r, BLOCK):
        j1 = min(j0 + BLOCK, r)
        for i in range(1, n):  # L w = b
            f = e[i - 1]
            for j in range(j0, j1):
                B[i, j] = B[i, j] - B[i - 1, j] * f
        dn = d[n - 1]
        for j in range(j0, j1):  # D L' x = w
            B[n - 1, j] = B[n - 1, j] / dn
        for i in range(n - 2, -1, -1):
            di, f = d[i], e[i]
            for j in range(j0, j1):
                B[i, j] = B[i, j] / di - B[i + 1, j] * f


@njit(cache=True)
def fold_grams(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, q: int, y: np.ndarray,
               fold: np.ndarray, folds: int):
    """``X'X`` (q, q) and ``X'y`` (q,) of the CSR matrix ``X`` (``indptr indices data``, q columns) over all its
    rows (index 0) and over the rows of each fold ``f`` (index ``f + 1``; ``fold`` the fold of every row, 0 ..
    ``folds - 1``): shapes (folds + 1, q, q) and (folds + 1, q). Each entry summed over the rows in their order."""
    G = np.zeros((folds + 1, q, q))
    b = np.zeros((folds + 1, q))
    for k in range(indptr.size - 1):
        g = fold[k] + 1
        yk = y[k]
        for s in range(indptr[k], indptr[k + 1]):
            a, va = indices[s], data[s]
            b[0, a] += va * yk
            b[g, a] += va * yk
            for t in range(indptr[k], indptr[k + 1]):
                c, vc = indices[t], data[t]
                G[0, a, c] += va * vc
                G[g, a, c] += va * vc
    return G, b


@njit(cache=True)
def fold_residuals(indptr: np.ndarray, indices: np.ndarray, data: np.ndarray, rows: np.ndarray, y: np.ndarray,
                   coef: np.ndarray) -> np.ndarray:
    """``y[rows] - X[rows] @ coef`` of the CSR matrix ``X``, each row's product summed over its entries in order."""
    out = np.empty(rows.size)
    for i in range(rows.size):
        k = rows[i]
        s = 0.0
        for t in range(indptr[k], indptr[k + 1]):
            s += data[t] * coef[indices[t]]
        out[i] = y[k] - s
    return out


@njit(cache=True)
def takahashi_diagonal(u0: np.ndarray, u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """``diag(A^-1)`` from the diagonals ``U[i, i]``, ``U[i, i+1]``, ``U[i, i+2]`` (each of length n, zero past
    the end) of A's upper banded Cholesky factor: Takahashi's recursion of
    :func:`humanjoint.paradigms.impedance.banded.banded_inverse_diagonal`, each step's arithmetic in its order."""
    n = u0.size
    s0 = np.zeros(n + 2)
    s1 = np.zeros(n + 2)
    s2 = np.zeros(n + 2)
    for i in range(n - 1, -1, -1):
        a, b, c = u0[i], u1[i], u2[i]
        s2[i] = -(b * s1[i + 1] + c * s0[i + 2]) / a
        s1[i] = -(b * s0[i + 1] + c * s1[i + 1]) / a
        s0[i] = 1.0 / (a * a) - (b * s1[i] + c * s2[i]) / a
    return s0[:n].copy()


@njit(cache=True)
def biquad_columns(b: np.ndarray, a: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Each column of ``X`` (n, m) through the second-order filter ``b``/``a`` (``a[0] = 1``) from zero state:
    ``scipy.signal.lfilter(b, a, X, axis=0)``, its transposed direct form II in its operation order."""
    n, m = X.shape
    Y = np.empty((n, m))
    for j in range(m):
        z0, z1 = 0.0, 0.0
        for k in range(n):
            x = X[k, j]
            y = z0 + b[0] * x
            z0 = z1 + x * b[1] - y * a[1]
            z1 = x * b[2] - y * a[2]
            Y[k, j] = y
    return Y
