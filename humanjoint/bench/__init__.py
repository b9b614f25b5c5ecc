"""The motor bench of thesis Chapter 6, simulated (it replaces the dSPACE 1104 rig)."""

from .motor import BenchResult, MotorBench, rotation_test, run_bench, simulate_bench, step_test

__all__ = ["BenchResult", "MotorBench", "rotation_test", "run_bench", "simulate_bench", "step_test"]
