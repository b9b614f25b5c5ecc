"""``humanjoint benchmark``: in-process speed measurements a user runs on their own machine.

One module per measurement: :mod:`.simulator` (one 20 s trial of the NMM),
:mod:`.profiles` (the Chapter 4 methods on built trials, beside the SLSQP
baseline), :mod:`.law` (one evaluation of a stiffness law), :mod:`.ingest` (a
long raw trial in a fresh process) and :mod:`.cohort` (whole builds on growing
cohorts). The workflow's own record of every job's time is
:mod:`humanjoint.workflow.benchmarks`.
"""
