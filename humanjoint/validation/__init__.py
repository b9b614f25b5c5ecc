"""Validation across subjects and trials, and which law terms are general (thesis 5.4, 7.1)."""
