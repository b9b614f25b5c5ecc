"""Fits of a forward model to trials: constant parameters (Chapters 2-3) and k(t), B profiles (Chapter 4).

:mod:`.paradigms` says which forward model scores a task's trials; :mod:`.constant`
fits constants of the NMM, :mod:`.profiles` the time-varying profiles, both on
the least-squares wrapper of :mod:`.lsq` and the shared simulation convention
of :mod:`.simulate`.
"""
