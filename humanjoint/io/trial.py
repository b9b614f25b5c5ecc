"""A trial on the analysis grid as the fitting stages use it (the analysis trial of docs/data-formats.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..nmm.params import ANALYSIS_DT


@dataclass(frozen=True)
class Trial:
    """One 50 Hz trial (docs/results.md columns, SI units).

    Attributes
    ----------
    t, theta, omega, alpha, D, dD, ddD, target : ndarray, shape (N,)
    subject, task : str
    number : int
    synthetic : bool
    """

    t: np.ndarray
    theta: np.ndarray
    omega: np.ndarray
    alpha: np.ndarray
    D: np.ndarray
    dD: np.ndarray
    ddD: np.ndarray
    target: np.ndarray
    subject: str = ""
    task: str = ""
    number: int = 0
    synthetic: bool = False

    @classmethod
    def from_frame(cls, frame: pd.DataFrame, meta: dict | None = None) -> Trial:
        meta = meta or {}
        cols = {c: frame[c].to_numpy(dtype=float) for c in ("t", "theta", "omega", "alpha", "D", "dD", "ddD", "target")}
        return cls(**cols, subject=str(meta.get("subject", "")), task=str(meta.get("task", "")),
                   number=int(meta.get("trial", 0)), synthetic=bool(meta.get("synthetic", False)))

    @classmethod
    def load(cls, path) -> Trial:
        from .trials import read_trial

        frame, meta = read_trial(path)
        return cls.from_frame(frame, meta)

    @property
    def n(self) -> int:
        return self.t.size

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if self.n > 1 else ANALYSIS_DT

    @property
    def law_signals(self) -> np.ndarray:
        """Measured D, D', D'' for a law, shape (N, 3)."""
        return np.column_stack([self.D, self.dD, self.ddD])

    def head(self, n: int) -> Trial:
        """The first ``n`` samples (e.g. the 1000 steps of a 20 s analysis window)."""
        fields = {k: getattr(self, k)[:n] for k in ("t", "theta", "omega", "alpha", "D", "dD", "ddD", "target")}
        return Trial(**fields, subject=self.subject, task=self.task, number=self.number, synthetic=self.synthetic)

