"""The many right-hand sides of the impedance's window solve through LAPACK's tridiagonal ``L D L'`` factor
(:func:`humanjoint.paradigms.impedance.banded.solve_window`; docs/methods/position.md, "Speed").

A whole-trial window of the ``full`` method solves ``A Z = [p y, C]`` for one
column per damping interval (150 on a 150 s trial) at every weight the
discrepancy principle tries. LAPACK's ``pttrs`` runs down one column at a
time, and each step of its two recurrences waits for the one before, so it
is bound by the latency of a multiply and a subtract; :func:`pttrs_rows`
does the same arithmetic, in the same order for every column, one row of
a block of columns at a time, so that the columns' independent steps
overlap. The result is ``pttrs``'s to the bit
(``tests/position/test_impedance.py`` checks it), in about a third of the
time.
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
