"""Subject constants of the neuro-motor model (NMM).

Every default below is the value fixed by ``docs/model.md`` (the project's reading of
thesis Section 2.4); each appears here once.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

#: Forearm + hand inertia about the elbow of a 1.75 m, 75 kg body [kg m^2]
#: (Chandler et al. averages; thesis Section 2.4.4, docs/model.md, "Plant").
J0_KG_M2 = 0.065
#: Reference body of ``J0_KG_M2``.
REFERENCE_HEIGHT_M = 1.75
REFERENCE_MASS_KG = 75.0

#: Stiffness bounds of the optimizer and of every law's output [N m/rad]
#: (thesis Eq. 4.3).
K_MIN = -50.0
K_MAX = 100.0

#: Analysis step of data, k(i), laws and scores [s] (thesis Section 4.2).
ANALYSIS_DT = 0.02
#: Default simulation step of plant, controller and forward model [s] (docs/model.md).
SIMULATION_DT = 0.001
#: Largest simulation step docs/model.md allows [s].
SIMULATION_DT_MAX = 0.005


@dataclass(frozen=True)
class NMMParams:
    """Constants of one subject's NMM (docs/model.md; thesis Section 2.4).

    Parameters
    ----------
    height_m, mass_kg : float
        Body height [m] and mass [kg]; they scale the inertia,
        ``J = J0 * (mass/75 kg) * (height/1.75 m)**2``.
    K0 : float
        Constant effective stiffness [N m/rad].
    B0 : float
        Constant effective damping [N m s/rad].
    Kp, Ki, Kd : float
        PID gains: [N m/rad], [N m/(rad s)], [N m s/rad] (Section 2.4.1).
    G : float
        Overall control gain [-] (swept in Section 3.2.1).
    tau_p, tau_v : float
        Proprioceptive and visual feedback delays [s] (Section 2.4.3).
    w_p, w_v : float
        Weights of the two channels in the fused estimate [-] (Section 2.4.2).
    J0 : float
        Inertia of the reference body [kg m^2].
    """

    height_m: float = REFERENCE_HEIGHT_M
    mass_kg: float = REFERENCE_MASS_KG
    K0: float = 1.2
    B0: float = 0.25
    Kp: float = 6.0
    Ki: float = 8.0
    Kd: float = 0.6
    G: float = 1.0
    tau_p: float = 0.15
    tau_v: float = 0.35
    w_p: float = 0.7828
    w_v: float = 0.2172
    J0: float = J0_KG_M2

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            value = getattr(self, field.name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"NMM parameter {field.name} must be a finite number, got {value!r}")
        for name in ("height_m", "mass_kg", "J0"):
            if getattr(self, name) <= 0:
                raise ValueError(f"NMM parameter {name} must be > 0, got {getattr(self, name)!r}")
        for name in ("tau_p", "tau_v", "w_p", "w_v"):
            if getattr(self, name) < 0:
                raise ValueError(f"NMM parameter {name} must be >= 0, got {getattr(self, name)!r}")

    @property
    def J(self) -> float:
        """Forearm + hand inertia about the elbow [kg m^2] (docs/model.md, "Plant")."""
        length_scale = self.height_m / REFERENCE_HEIGHT_M
        mass_scale = self.mass_kg / REFERENCE_MASS_KG
        return self.J0 * mass_scale * length_scale**2

    def replace(self, **changes: float) -> NMMParams:
        """A copy with some constants changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def names(cls) -> tuple[str, ...]:
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_mapping(cls, values: dict, *, source: str = "parameters") -> NMMParams:
        """Build from a mapping such as ``SUBJECT.json``; unknown keys are an error.

        Keys that are not NMM constants but commonly sit beside them in a
        subject entry (``age``, ``raw_dir``, ...) must be removed by the caller.
        """
        unknown = sorted(set(values) - set(cls.names()))
        if unknown:
            raise ValueError(
                f"{source}: unknown NMM parameter(s) {unknown}; allowed: {list(cls.names())}"
            )
        converted = {}
        for key, value in values.items():
            try:
                converted[key] = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{source}: parameter {key} must be a number, got {value!r}") from None
        try:
            return cls(**converted)
        except ValueError as exc:
            raise ValueError(f"{source}: {exc}") from None

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)

    @classmethod
    def load(cls, path) -> NMMParams:
        """Read constants from a JSON file (``{subject}_nmm.json`` of the workflow, or any ``SUBJECT.json``)."""
        import json
        from pathlib import Path

        return cls.from_mapping(json.loads(Path(path).read_text()), source=str(path))
