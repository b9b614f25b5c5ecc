"""The workflow's plumbing: result paths, atomic writes, provenance, status tables, the run wrapper.

The science (:mod:`humanjoint.nmm`, ``io``, ``synth``, ``fit``, ``laws``,
``validation``, ``bench``, ``figures``, ``sweeps``) computes and returns; the
modules here read and write the files of ``results/`` and are what the rule
scripts of ``workflow/scripts/`` call. Nothing in the science imports this
package.
"""
