"""Predictive stiffness laws: term names, parsing and evaluation (docs/model.md, thesis Ch. 5).

A law is ``k = sum_j c_j * phi_j(z)`` with ``phi_0 = 1`` and the other ``phi_j``
monomials of the seven signals ``z = (theta, omega, alpha, D, dD, ddD, err)``.
A term is written as factors joined by ``*``, each ``signal`` or
``signal^power``: ``D*dD*theta``, ``alpha^3``, ``1``. The canonical spelling
sorts the factors by name (ASCII order, so ``D`` before ``dD`` before
``theta``) and merges repeats (``D*D`` is ``D^2``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: Signal order of the exponent matrix (docs/model.md, "The predictive stiffness law").
SIGNALS: tuple[str, ...] = ("theta", "omega", "alpha", "D", "dD", "ddD", "err")
#: SI unit of each signal.
SIGNAL_UNITS: dict[str, str] = {
    "theta": "rad",
    "omega": "rad/s",
    "alpha": "rad/s^2",
    "D": "N m",
    "dD": "N m/s",
    "ddD": "N m/s^2",
    "err": "rad",
}
#: Signals measured in angle units: a law read with degree regressors scales them.
ANGULAR_SIGNALS: frozenset[str] = frozenset({"theta", "omega", "alpha", "err"})
_INDEX = {name: i for i, name in enumerate(SIGNALS)}


class LawError(ValueError):
    """A term name or law file that cannot be read."""


def parse_term(name: str) -> np.ndarray:
    """Exponents of one term over :data:`SIGNALS`.

    Parameters
    ----------
    name : str
        Term name such as ``"D*dD*theta"``, ``"alpha^3"`` or ``"1"``.

    Returns
    -------
    ndarray of int, shape (7,)
        Power of each signal, in :data:`SIGNALS` order.
    """
    if not isinstance(name, str):
        raise LawError(f"term name must be a string, got {name!r}")
    text = name.replace(" ", "")
    powers = np.zeros(len(SIGNALS), dtype=np.int64)
    if text in ("1", "C", "const"):
        return powers
    if not text:
        raise LawError("empty term name")
    for factor in text.split("*"):
        signal, _, power_text = factor.partition("^")
        if signal not in _INDEX:
            raise LawError(
                f"unknown signal {signal!r} in term {name!r}; signals are {', '.join(SIGNALS)} "
                "(and '1' for the constant)"
            )
        if power_text:
            if not power_text.isdigit() or int(power_text) < 1:
                raise LawError(f"bad power {power_text!r} in term {name!r}; use a positive integer")
            power = int(power_text)
        else:
            power = 1
        powers[_INDEX[signal]] += power
    return powers


def term_name(powers) -> str:
    """Canonical name of a term from its exponents (inverse of :func:`parse_term`)."""
    parts = []
    for signal in sorted(SIGNALS):
        p = int(powers[_INDEX[signal]])
        if p == 1:
            parts.append(signal)
        elif p > 1:
            parts.append(f"{signal}^{p}")
    return "*".join(parts) if parts else "1"


def canonical(name: str) -> str:
    """Canonical spelling of a term name."""
    return term_name(parse_term(name))


_BASE_UNITS: dict[str, dict[str, int]] = {
    "theta": {"rad": 1},
    "omega": {"rad": 1, "s": -1},
    "alpha": {"rad": 1, "s": -2},
    "D": {"N": 1, "m": 1},
    "dD": {"N": 1, "m": 1, "s": -1},
    "ddD": {"N": 1, "m": 1, "s": -2},
    "err": {"rad": 1},
}


def term_unit(powers) -> str:
    """SI unit of a term's coefficient, k being in N m/rad (e.g. ``s/(N m rad^2)``)."""
    unit = {"N": 1, "m": 1, "rad": -1, "s": 0}
    for signal, p in zip(SIGNALS, powers):
        for sym, e in _BASE_UNITS[signal].items():
            unit[sym] -= int(p) * e

    def fmt(items):
        return " ".join(sym if e == 1 else f"{sym}^{e}" for sym, e in items)

    order = ("N", "m", "s", "rad")
    top = fmt((s, unit[s]) for s in order if unit[s] > 0) or "1"
    bottom = fmt((s, -unit[s]) for s in order if unit[s] < 0)
    if not bottom:
        return top
    return f"{top}/({bottom})" if " " in bottom else f"{top}/{bottom}"


@dataclass(frozen=True)
class StiffnessLaw:
    """A stiffness law ``k(z) = sum_j c_j phi_j(z)`` in SI units.

    Parameters
    ----------
    terms : tuple of str
        Canonical term names.
    coefficients : tuple of float
        One coefficient per term, SI (k in N m/rad, signals in SI units).
    k_min, k_max : float
        Bounds applied to the law's output [N m/rad] (thesis Eq. 4.3).
    """

    terms: tuple[str, ...]
    coefficients: tuple[float, ...]
    k_min: float = -50.0
    k_max: float = 100.0

    def __post_init__(self) -> None:
        if len(self.terms) != len(self.coefficients):
            raise LawError("a law needs one coefficient per term")
        names = [canonical(t) for t in self.terms]
        if len(set(names)) != len(names):
            raise LawError(f"duplicate terms in law: {names}")
        for t, c in zip(names, self.coefficients):
            if not math.isfinite(float(c)):
                raise LawError(f"coefficient of {t} is not finite: {c!r}")
        if not self.k_min < self.k_max:
            raise LawError(f"k_min {self.k_min} must be below k_max {self.k_max}")
        object.__setattr__(self, "terms", tuple(names))
        object.__setattr__(self, "coefficients", tuple(float(c) for c in self.coefficients))
        object.__setattr__(self, "_exponents", np.array([parse_term(t) for t in names], dtype=np.int64).reshape(-1, len(SIGNALS)))
        object.__setattr__(self, "_coefs", np.array(self.coefficients, dtype=np.float64))

    # -- construction -------------------------------------------------------
    @classmethod
    def from_dict(cls, mapping: dict, *, source: str = "law", **bounds) -> StiffnessLaw:
        if not isinstance(mapping, dict) or not mapping:
            raise LawError(f"{source}: a law is a non-empty mapping of term name to coefficient")
        terms, coefs = [], []
        for key, value in mapping.items():
            try:
                terms.append(canonical(key))
            except LawError as exc:
                raise LawError(f"{source}: {exc}") from None
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise LawError(f"{source}: coefficient of {key!r} must be a number, got {value!r}")
            coefs.append(float(value))
        try:
            return cls(tuple(terms), tuple(coefs), **bounds)
        except LawError as exc:
            raise LawError(f"{source}: {exc}") from None

    @classmethod
    def load(cls, path, **bounds) -> StiffnessLaw:
        """Read a ``law.json`` (``{"term": coefficient, ...}``, SI units)."""
        path = Path(path)
        try:
            mapping = json.loads(path.read_text())
        except FileNotFoundError:
            raise LawError(f"{path}: no such law file") from None
        except json.JSONDecodeError as exc:
            raise LawError(f"{path}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        return cls.from_dict(mapping, source=str(path), **bounds)

    def to_dict(self) -> dict[str, float]:
        return dict(zip(self.terms, self.coefficients))

    # -- evaluation ---------------------------------------------------------
    @property
    def exponents(self) -> np.ndarray:
        """Exponent matrix, shape (n_terms, 7), columns in :data:`SIGNALS` order."""
        return self._exponents

    @property
    def coefs(self) -> np.ndarray:
        return self._coefs

    def features(self, signals: np.ndarray) -> np.ndarray:
        """Term values, shape (n, n_terms), from signals of shape (n, 7)."""
        signals = np.asarray(signals, dtype=float)
        return design_matrix(signals, self._exponents)

    def raw(self, signals: np.ndarray) -> np.ndarray:
        """Unclipped law output [N m/rad] for signals of shape (n, 7) or (7,)."""
        signals = np.asarray(signals, dtype=float)
        single = signals.ndim == 1
        out = self.features(np.atleast_2d(signals)) @ self._coefs
        return out[0] if single else out

    def __call__(self, signals: np.ndarray) -> np.ndarray:
        """Law output clipped to ``[k_min, k_max]`` [N m/rad]."""
        return np.clip(self.raw(signals), self.k_min, self.k_max)

    def evaluate(self, theta: float = 0.0, omega: float = 0.0, alpha: float = 0.0, D: float = 0.0,
                 dD: float = 0.0, ddD: float = 0.0, err: float = 0.0) -> float:
        """k [N m/rad] from one sample of the signals (SI), clipped to the bounds.

        The fast path for a controller loop: plain Python arithmetic generated
        once per law (see :meth:`compiled`), about a microsecond per call.
        """
        return self.compiled()(theta, omega, alpha, D, dD, ddD, err)

    def compiled(self):
        """A plain-Python function ``k(theta, omega, alpha, D, dD, ddD, err)`` of this law.

        The monomials are written out as products (``D*dD*theta``), the
        coefficients inlined, the bounds applied; no numpy, so the call costs
        no array set-up. Generated once and cached on the law.
        """
        fn = self.__dict__.get("_compiled")
        if fn is None:
            parts = []
            for coef, powers in zip(self.coefficients, self._exponents):
                factors = [repr(float(coef))]
                for signal, p in zip(SIGNALS, powers):
                    factors += [signal] * int(p)
                parts.append("*".join(factors))
            body = " + ".join(parts) if parts else "0.0"
            source = (f"def k({', '.join(SIGNALS)}):\n"
                      f"    value = {body}\n"
                      f"    if value < {self.k_min!r}:\n        return {self.k_min!r}\n"
                      f"    if value > {self.k_max!r}:\n        return {self.k_max!r}\n"
                      f"    return value\n")
            namespace: dict = {}
            exec(compile(source, f"<law {self.to_dict()}>", "exec"), namespace)  # noqa: S102 (our own text)
            fn = namespace["k"]
            object.__setattr__(self, "_compiled", fn)
        return fn

    # -- units --------------------------------------------------------------
    def to_degree_regressors(self) -> StiffnessLaw:
        """The same law with angular signals read in degrees (k stays in N m/rad).

        A coefficient multiplying ``prod z_s^p_s`` scales by
        ``(pi/180)^(sum of angular powers)``; this is how the thesis's tables are
        read (docs/model.md, "Degree and SI regressors").
        """
        return self._scaled(math.pi / 180.0)

    def from_degree_regressors(self) -> StiffnessLaw:
        """Inverse of :meth:`to_degree_regressors`: a degree-based law to SI."""
        return self._scaled(180.0 / math.pi)

    def _scaled(self, factor: float) -> StiffnessLaw:
        angular = np.array([s in ANGULAR_SIGNALS for s in SIGNALS])
        powers = (self._exponents * angular).sum(axis=1)
        coefs = tuple(c * factor**int(p) for c, p in zip(self.coefficients, powers))
        return StiffnessLaw(self.terms, coefs, self.k_min, self.k_max)


def design_matrix(signals: np.ndarray, exponents: np.ndarray) -> np.ndarray:
    """Monomial values ``prod_s z_s^p_s``, shape (n, n_terms).

    Parameters
    ----------
    signals : ndarray, shape (n, n_signals)
        Columns in :data:`SIGNALS` order (or any other signal set's, e.g. the
        position law's), SI units.
    exponents : ndarray of int, shape (n_terms, n_signals)
    """
    signals = np.asarray(signals, dtype=float)
    out = np.ones((signals.shape[0], exponents.shape[0]))
    for j, powers in enumerate(exponents):
        for s, p in enumerate(powers):
            if p:
                out[:, j] *= signals[:, s] ** int(p)
    return out
