"""Figure stages, one module per chapter, so that a figure's jobs re-run only when its own drawing code changes.

Each loads a figure's data from the workflow's files, calls the drawing
function of :mod:`humanjoint.figures` and writes the PNG.
"""
