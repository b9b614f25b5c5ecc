"""Stage ``kernels``: the package's numba kernels compiled into numba's cache once, before the jobs that run them.

A kernel decorated ``@njit(cache=True)`` is compiled on its first call in a
process that finds no cached machine code for its argument types, and the
result is written to numba's cache (``__pycache__`` beside the module, or
``NUMBA_CACHE_DIR``). Without this stage the first jobs of a fresh checkout
would each compile the same kernels side by side (tens of seconds each);
with it one job per kernel module compiles them, and every later job loads
them (docs/performance.md, "Compiled kernels").

Each group is compiled by calling the kernels through the functions the
stages call, on a short made-up trial, so that they are compiled for the
argument types the stages pass; the timing file of every job
(:func:`humanjoint.workflow.runner.compiled_kernels`) shows any kernel a
later job still had to compile.
"""

from __future__ import annotations

import importlib
import logging
import os
import time

import numpy as np

from ..atomic import write_json

#: Kernel group -> the module whose ``@njit`` kernels it compiles (each a job of rule ``kernels``).
KERNEL_MODULES = {
    "simulator": "humanjoint.nmm.kernel",
    "jacobian": "humanjoint.nmm.jacobian",
    "screen": "humanjoint.laws.screen",
    "impedance": "humanjoint.paradigms.impedance.compiled",
}
_STEPS = 60  # analysis steps of the made-up trial (1.2 s at 50 Hz): enough for two damping intervals


def _trial():
    """A short made-up disturbance trial built the way the stages build theirs (a frame -> Trial)."""
    import pandas as pd

    from ...io.trial import Trial

    t = np.arange(_STEPS) * 0.02
    D = 0.5 * np.sin(2 * np.pi * 0.7 * t)
    frame = pd.DataFrame({"t": t, "theta": 0.1 * np.sin(2 * np.pi * 0.7 * t), "omega": 0.0, "alpha": 0.0, "D": D,
                          "dD": np.gradient(D, t), "ddD": 0.0, "target": 0.0})
    return Trial.from_frame(frame, {"subject": "warm-up", "task": "disturbance", "trial": 1})


def _warm_simulator() -> None:
    from ...laws.closed_loop import ClosedLoop
    from ...nmm import NMMParams, StiffnessLaw, simulate

    params, trial = NMMParams(), _trial()
    law = StiffnessLaw.from_dict({"1": 1.0, "theta": 0.5, "D*dD": 0.1})
    simulate(params, trial.D, trial.target)  # constant stiffness
    simulate(params, trial.D, trial.target, stiffness=np.full(trial.n, 1.2), damping=np.full(trial.n, 0.3))
    simulate(params, trial.D, trial.target, law=law, law_signals=trial.law_signals)
    fine = np.repeat(trial.D, 20)  # 1 kHz inputs with a plant torque of their own, as the synthetic cohort's
    simulate(params, fine, np.zeros_like(fine), input_dt=0.001, plant_torque=fine)
    ClosedLoop(params, trial).run(law)


def _warm_jacobian() -> None:
    from scipy import sparse

    from ...nmm import NMMParams
    from ...nmm.jacobian import simulate_jacobian

    params, trial = NMMParams(), _trial()
    k, B = np.full(trial.n, 1.2), np.full(trial.n, 0.3)
    groups = np.arange(trial.n) // 50
    simulate_jacobian(params, trial.D, trial.target, k, B, groups)  # a column per step and per group
    simulate_jacobian(params, trial.D, trial.target, k, B, groups, k_cols=(0, 0), g_cols=(0, 0))  # no columns
    basis = sparse.csr_matrix(np.tril(np.ones((trial.n, 4))))
    simulate_jacobian(params, trial.D, trial.target, k, B, groups, k_basis=basis, w_basis=basis,
                      torque=np.zeros(trial.n))


def _warm_screen() -> None:
    from ...laws.screen import _lasso_cd

    gram = np.array([[1.0, 0.2], [0.2, 1.0]])
    _lasso_cd(gram, np.array([0.5, 0.1]), 0.1, np.zeros(2))


def _warm_impedance() -> None:
    from ...paradigms.impedance.background import choose_knots
    from ...paradigms.impedance.banded import solve_window
    from ...paradigms.impedance.reflex import _columns

    n = 400  # a 2 s position window at 200 Hz: k per step, 20 damping intervals (the tridiagonal kernel's columns)
    t = np.arange(n) * 0.005
    p, omega = 0.01 * np.sin(2 * np.pi * 3.0 * t), 0.2 * np.cos(2 * np.pi * 3.0 * t)
    y = 50.0 * p + 0.8 * omega + 0.1 * np.sin(2 * np.pi * 0.3 * t)
    solve_window(p, omega, y, 1e-4, np.arange(n) // 20).k_variance()  # the solve and its band
    choose_knots(p, omega, y, 0.005, 0.5, candidates=(float("inf"), 1.0))  # the knot choice's held-out fits
    _columns(t, omega, 0.005, 0.04, 5.0, 0.7)  # the reflex pathway's low-pass


_WARM = {"simulator": _warm_simulator, "jacobian": _warm_jacobian, "screen": _warm_screen,
         "impedance": _warm_impedance}


def compile_kernels(group: str, out_json, log: logging.Logger | None = None) -> dict:
    """Rule ``kernels``: compile (or load) one group's kernels and write what was compiled to ``out_json``.

    The file records, per kernel of the group's module, the argument types it
    is now compiled for and whether they were compiled here or loaded from
    the cache, with numba's version and the seconds taken: a record of the
    run (under ``results/benchmarks/``), not a result.
    """
    import numba
    from numba.core.dispatcher import Dispatcher

    log = log or logging.getLogger(__name__)
    if group not in KERNEL_MODULES:
        raise ValueError(f"unknown kernel group {group!r}; known: {', '.join(KERNEL_MODULES)}")
    start = time.perf_counter()
    _WARM[group]()
    module = importlib.import_module(KERNEL_MODULES[group])
    kernels = {}
    for name, value in sorted(vars(module).items()):
        if isinstance(value, Dispatcher) and value.py_func.__module__ == module.__name__:
            stats = value.stats
            kernels[name] = {"signatures": [str(s) for s in value.signatures],
                             "compiled": sum(stats.cache_misses.values()), "loaded": sum(stats.cache_hits.values())}
    inner = [name for name, k in kernels.items() if not k["signatures"]]
    if inner:  # a kernel that only other kernels call is compiled into its callers, without an entry of its own
        log.info("%s: not called from Python by the warm-up (compiled into the kernels that call them): %s",
                 module.__name__, ", ".join(inner))
    seconds = time.perf_counter() - start
    record = {"group": group, "module": module.__name__, "numba": numba.__version__,
              "cache_dir": os.environ.get("NUMBA_CACHE_DIR") or "__pycache__ beside the module",
              "seconds": seconds, "kernels": kernels}
    for name, k in kernels.items():
        log.info("%s.%s: %d signature(s), %d compiled, %d loaded from the cache", module.__name__, name,
                 len(k["signatures"]), k["compiled"], k["loaded"])
    log.info("%s kernels ready in %.2f s", group, seconds)
    write_json(record, out_json)
    return record
