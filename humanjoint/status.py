"""Outcome labels carried through every table (never a silent number).

A row whose ``status`` is not :data:`OK` holds no score that may be used:
tables keep the row, figures draw it as failed. Which result tables carry a
status, and the check a build passes, are in :mod:`humanjoint.workflow.status_tables`.
"""

OK = "ok"
#: |theta| left the plausible range; the simulation was stopped.
DIVERGED = "diverged"
#: The closed loop with these constants is not asymptotically stable
#: (Routh-Hurwitz, see :func:`humanjoint.sweeps.closed_loop_stable`),
#: whether or not |theta| left the range within the trial.
UNSTABLE = "unstable"
#: The optimizer stopped without meeting its convergence test.
NOT_CONVERGED = "not_converged"
#: A law's output sat at a stiffness bound for part of the trial.
PINNED = "pinned"
#: The job could not produce a result (message in the log).
FAILED = "failed"

ALL = (OK, DIVERGED, UNSTABLE, NOT_CONVERGED, PINNED, FAILED)

