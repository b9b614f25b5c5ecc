"""The Chapter 4 constraints of a profile, written once in physical units and converted to each grid.

Thesis Sections 4.2-4.5, for every paradigm's k(t) and B::

    k_min <= k(t) <= k_max                                   Eq. 4.3
    |dk/dt| <= k' / dt_ref           |k(i) - k(i-1)| <= k'                 Eq. 4.4
    |d2k/dt2| <= k'' / dt_ref^2      |k(i-1) - 2 k(i) + k(i+1)| <= k''     Eq. 4.9
    B_min <= B_j <= B_max, B constant over intervals of interval_s     Eq. 4.15

The thesis writes k' and k'' per step of its 20 ms grid (``dt_ref``);
:class:`Constraints` holds them as rates, and :meth:`Constraints.on_grid`
turns them into the per-step limits of a paradigm's grid
(:class:`ProfileConstraints`: 200 N m/rad per 20 ms is 50 per 5 ms step).
Limits given per step of a grid (:meth:`Constraints.from_steps`) are used as
given on that grid, so no round trip through a rate changes their last bit.

The rows a window of steps ``[c0, c1)`` must meet are built here once
(:func:`window_stencils`, :func:`difference_rows`, :class:`WindowRows`), the
held values before ``c0`` counted, so that smoothness runs on across windows;
:func:`violations` counts the rows a profile breaks.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import sparse

#: The thesis's analysis step, in which its k' and k'' are written [s] (Section 4.2).
THESIS_DT = 0.02
#: Fewest analysis steps an interval may have (a second difference needs three).
MIN_INTERVAL_STEPS = 3


@dataclass(frozen=True)
class ProfileConstraints:
    """The constraints on one analysis grid, per step (thesis Sections 4.2-4.5; defaults from docs/model.md).

    Parameters
    ----------
    k_min, k_max : float
        Stiffness bounds [N m/rad] (Eq. 4.3).
    dk_max : float
        Largest change of k between analysis steps, k' [N m/rad] (Eq. 4.4).
    ddk_max : float
        Largest second difference of k, k'' [N m/rad] (Eq. 4.9).
    interval_steps : int
        Analysis steps per interval: 50 = 1 s at 50 Hz (Section 4.2.1); also
        the length over which B is constant (Eq. 4.15).
    optimize_damping : bool
        Optimize the per-interval B with k (Section 4.5); otherwise B stays at
        the trial's (or subject's) constant.
    B_min, B_max : float
        Damping bounds [N m s/rad], ``0 <= B_min < B_max``.
    """

    k_min: float = -50.0
    k_max: float = 100.0
    dk_max: float = 200.0
    ddk_max: float = 2.0
    interval_steps: int = 50
    optimize_damping: bool = True
    B_min: float = 0.02
    B_max: float = 2.0

    def __post_init__(self) -> None:
        if not self.k_min < self.k_max:
            raise ValueError(f"k_min ({self.k_min}) must be below k_max ({self.k_max})")
        for name in ("dk_max", "ddk_max"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if int(self.interval_steps) != self.interval_steps or self.interval_steps < MIN_INTERVAL_STEPS:
            raise ValueError(f"interval_steps must be an integer >= {MIN_INTERVAL_STEPS}, got {self.interval_steps!r}")
        if not 0 <= self.B_min < self.B_max:
            raise ValueError(f"need 0 <= B_min < B_max, got {self.B_min}, {self.B_max}")

    @property
    def dk_implied(self) -> bool:
        """The first-difference bound can never bind when k' >= k_max - k_min."""
        return self.dk_max >= self.k_max - self.k_min


@dataclass(frozen=True)
class Constraints:
    """The Chapter 4 constraints in physical units (defaults: the thesis's, docs/model.md).

    Parameters
    ----------
    k_min, k_max : float
        Stiffness bounds [N m/rad] (Eq. 4.3); a paradigm has its own
        (:attr:`humanjoint.paradigms.base.Paradigm.limits`).
    dk_max_per_s : float
        Largest rate of change of k [N m/rad/s]: the thesis's k' = 200 per 20 ms step is 10 000 (Eq. 4.4).
    ddk_max_per_s2 : float
        Largest second derivative of k [N m/rad/s^2]: k'' = 2 per (20 ms)^2 is 5 000 (Eq. 4.9).
    interval_s : float
        Interval length [s]: B's piecewise-constant span and the interval method's window (Section 4.2.1).
    optimize_damping : bool
        Optimize B per interval with k (Section 4.5); else B stays at the trial's constant.
    B_min, B_max : float
        Damping bounds [N m s/rad].
    written : (float, float, float), optional
        ``(dt, k', k'')``: the per-step limits as given, on the grid they were
        given for (:meth:`from_steps`); that grid gets them unconverted.
    """

    k_min: float = -50.0
    k_max: float = 100.0
    dk_max_per_s: float = 200.0 / THESIS_DT
    ddk_max_per_s2: float = 2.0 / THESIS_DT ** 2
    interval_s: float = 1.0
    optimize_damping: bool = True
    B_min: float = 0.02
    B_max: float = 2.0
    written: tuple[float, float, float] | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        if not self.k_min < self.k_max:
            raise ValueError(f"k_min {self.k_min} must be below k_max {self.k_max}")
        if not 0 <= self.B_min < self.B_max:
            raise ValueError(f"need 0 <= B_min < B_max, got {self.B_min}, {self.B_max}")
        for name in ("dk_max_per_s", "ddk_max_per_s2", "interval_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Constraints.{name} must be > 0, got {getattr(self, name)!r}")

    @classmethod
    def from_steps(cls, dt: float = THESIS_DT, dk_max: float = 200.0, ddk_max: float = 2.0,
                   **kwargs) -> Constraints:
        """From k' and k'' per step of a grid of step ``dt`` [s] (thesis Eqs. 4.4, 4.9 on its 20 ms grid)."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt!r}")
        return cls(dk_max_per_s=dk_max / dt, ddk_max_per_s2=ddk_max / dt ** 2, written=(dt, dk_max, ddk_max),
                   **kwargs)

    def per_step(self, dt: float) -> tuple[float, float, int]:
        """k' and k'' per step of ``dt`` [N m/rad] and the interval in steps (at least 3)."""
        if self.written is not None and dt == self.written[0]:
            dk, ddk = self.written[1], self.written[2]
        else:
            dk, ddk = self.dk_max_per_s * dt, self.ddk_max_per_s2 * dt ** 2
        return dk, ddk, max(MIN_INTERVAL_STEPS, int(round(self.interval_s / dt)))

    def on_grid(self, dt: float) -> ProfileConstraints:
        """The per-step constraints on a grid of step ``dt`` [s]."""
        dk, ddk, steps = self.per_step(dt)
        return ProfileConstraints(k_min=self.k_min, k_max=self.k_max, dk_max=dk, ddk_max=ddk, interval_steps=steps,
                                  optimize_damping=self.optimize_damping, B_min=self.B_min, B_max=self.B_max)

    def record(self) -> dict:
        """The constraints as their physical keys (what a profile's metadata stores)."""
        return {"k_min": self.k_min, "k_max": self.k_max, "dk_max_per_s": self.dk_max_per_s,
                "ddk_max_per_s2": self.ddk_max_per_s2, "interval_s": self.interval_s,
                "optimize_damping": self.optimize_damping, "B_min": self.B_min, "B_max": self.B_max}


def on_grid(constraints: Constraints | ProfileConstraints, dt: float) -> ProfileConstraints:
    """``constraints`` per step of ``dt``: converted if physical, as given if already per step."""
    return constraints if isinstance(constraints, ProfileConstraints) else constraints.on_grid(dt)


# ---- the rows, built once ------------------------------------------------------------

@dataclass(frozen=True)
class Stencil:
    """One family of difference rows: ``|sum_o w_o k(i + o)| <= limit`` for every ``i`` in ``centres``."""

    centres: np.ndarray
    offsets: tuple[int, ...]
    weights: tuple[float, ...]
    limit: float
    #: ``"dd"`` second differences (Eq. 4.9), ``"d"`` first differences (Eq. 4.4)
    kind: str

    def values(self, k: np.ndarray) -> np.ndarray:
        """The rows' values for a whole-trial profile ``k``."""
        return sum(w * k[self.centres + o] for o, w in zip(self.offsets, self.weights))

    def matrix(self, n: int) -> sparse.csr_matrix:
        """The rows over all ``n`` steps of the trial, shape ``(len(centres), n)``."""
        m, width = self.centres.size, len(self.offsets)
        return sparse.csr_matrix((np.tile(self.weights, m), (np.repeat(np.arange(m), width),
                                                             (self.centres[:, None] + list(self.offsets)).ravel())),
                                 shape=(m, n))


def window_stencils(c: ProfileConstraints, c0: int, c1: int) -> list[Stencil]:
    """The difference rows a window ``[c0, c1)`` owns: every row whose last step lies in it.

    Second differences centred at ``i`` with ``i - 1 >= 0``, ``i + 1 < c1`` and
    ``i + 1 >= c0``; first differences ending at ``i`` in the window (left out
    when the k bounds already imply them, :attr:`ProfileConstraints.dk_implied`).
    Over a sequence of windows every row of the trial is met exactly once, the
    held values before ``c0`` entering as constants.
    """
    out = [Stencil(np.arange(max(c0 - 1, 1), c1 - 1), (-1, 0, 1), (1.0, -2.0, 1.0), c.ddk_max, "dd")]
    if not c.dk_implied:
        out.append(Stencil(np.arange(max(c0, 1), c1), (-1, 0), (-1.0, 1.0), c.dk_max, "d"))
    return out


def difference_rows(stencils: list[Stencil], c0: int, width: int) -> tuple[sparse.csr_matrix, np.ndarray]:
    """The stencils' rows on the window's own variables (columns ``0..width``; step ``c0`` is column 0),
    the held steps before ``c0`` left out, and each row's limit.

    Built with whole-array operations, row after row in the stencils' order (a window of the ``full`` method
    owns ~60 000 rows, too many for a loop in Python)."""
    rows, cols, vals, bound = [np.zeros(0, dtype=np.int64)], [np.zeros(0, dtype=np.int64)], [np.zeros(0)], [np.zeros(0)]
    r = 0
    for stencil in stencils:
        m = stencil.centres.size
        steps = np.asarray(stencil.centres, dtype=np.int64)[:, None] + np.asarray(stencil.offsets, dtype=np.int64)
        inside = steps >= c0
        rows.append(np.broadcast_to(r + np.arange(m, dtype=np.int64)[:, None], steps.shape)[inside])
        cols.append(steps[inside] - c0)
        vals.append(np.broadcast_to(np.asarray(stencil.weights, dtype=float), steps.shape)[inside])
        bound.append(np.full(m, float(stencil.limit)))
        r += m
    rows, cols, vals = np.concatenate(rows), np.concatenate(cols), np.concatenate(vals)
    return sparse.csr_matrix((vals, (rows, cols)), shape=(r, width)), np.concatenate(bound)


class WindowRows:
    """Every constraint of a window ``x = (k[c0:c1], B[g0:g1], free)`` as one-sided rows ``A x <= b``.

    The box rows of k and B (Eq. 4.3, 4.15) and the difference rows the window
    owns (:func:`window_stencils`), the held k before ``c0`` moved to the right.
    ``A`` is the same at every x; :meth:`bounds` gives ``b`` for a step ``d`` from x.
    """

    def __init__(self, c: ProfileConstraints, c0: int, c1: int, n_damping: int = 0, n_free: int = 0):
        from .qp import stack_rows

        self.c, self.c0, self.c1 = c, c0, c1
        self.n, self.nb, self.nf = c1 - c0, n_damping, n_free
        free = np.full(self.nf, np.inf)  # coefficients no row bounds (a background spline): columns only
        self.lo = np.concatenate([np.full(self.n, c.k_min), np.full(self.nb, c.B_min), -free])
        self.hi = np.concatenate([np.full(self.n, c.k_max), np.full(self.nb, c.B_max), free])
        self.stencils = window_stencils(c, c0, c1)
        width = self.n + self.nb + self.nf
        self.C, self.limit = difference_rows(self.stencils, c0, width)
        self.A, _ = stack_rows(width, self.lo, self.hi, self.C, -self.limit, self.limit)

    def bounds(self, k: np.ndarray, x: np.ndarray) -> np.ndarray:
        """``b`` of ``A d <= b`` for a step ``d`` from ``x``; ``k`` the whole trial's profile with ``x`` in place."""
        from .qp import stack_bounds

        value = np.concatenate([s.values(k) for s in self.stencils]) if self.stencils else np.zeros(0)
        return stack_bounds(self.lo - x, self.hi - x, -self.limit - value, self.limit - value)


def violations(k: np.ndarray, B: np.ndarray, c: ProfileConstraints, held: tuple[float, ...] = (),
               tol: float = 1e-9) -> int:
    """How many constraints ``(k, B)`` breaks, ``held`` the (up to two) held k values before ``k``.

    A row counts as broken beyond a relative tolerance: ``tol`` of the largest
    |k| for the bounds and second differences, 1e-9 of k' for first differences.
    """
    held = tuple(float(v) for v in held)[-2:]
    full = np.concatenate([held, k]) if held else np.asarray(k, dtype=float)
    scale = max(1.0, float(np.max(np.abs(full)))) if full.size else 1.0
    count = int(np.sum(k < c.k_min - tol * scale) + np.sum(k > c.k_max + tol * scale))
    if not c.dk_implied:
        first = full[-(k.size + 1):] if held else full
        count += int(np.sum(np.abs(np.diff(first)) > c.dk_max * (1 + 1e-9)))
    count += int(np.sum(np.abs(np.diff(full, 2)) > c.ddk_max * (1 + 1e-9) + tol * scale))
    if c.optimize_damping and B.size:
        count += int(np.sum(B < c.B_min - tol) + np.sum(B > c.B_max + tol))
    return count
