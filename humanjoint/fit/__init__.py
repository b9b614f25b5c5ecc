"""Fits of the NMM to trials: constant parameters (Ch. 3) and k(t), B profiles (Ch. 4)."""
