"""Comparing two results trees: exact values, NaN equal to NaN, timings and run records left out."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from humanjoint.workflow.compare import compare_results, main, result_files


def tree(root, sse=0.5, seconds=1.0, k=2.0):
    (root / "profiles").mkdir(parents=True)
    pd.DataFrame({"trial": [1, 2], "sse_profile": [sse, np.nan], "seconds": [seconds, 2.0]}).to_csv(
        root / "profiles" / "summary.csv", index=False)
    pd.DataFrame({"t": [0.0, 0.02], "k": [k, np.nan]}).to_parquet(root / "profiles" / "p.parquet")
    (root / "profiles" / "row.json").write_text(json.dumps({"sse": float("nan"), "seconds": seconds}))
    (root / "benchmarks").mkdir()
    (root / "benchmarks" / "summary.csv").write_text(f"s\n{seconds}\n")
    (root / "profiles" / ".p.parquet.123.tmp").write_text("litter")
    return root


def test_identical_results_with_different_timings_agree(tmp_path, capsys):
    a, b = tree(tmp_path / "a"), tree(tmp_path / "b", seconds=9.0)
    assert result_files(a) == {"profiles/summary.csv", "profiles/p.parquet", "profiles/row.json"}
    assert compare_results(a, b) == []
    assert main([str(a), str(b)]) == 0
    assert "3 result files identical" in capsys.readouterr().out


def test_a_changed_number_or_a_missing_file_is_reported(tmp_path):
    a = tree(tmp_path / "a")
    b = tree(tmp_path / "b", sse=0.5 + 1e-15, k=2.0 + 1e-15)
    (b / "profiles" / "extra.csv").write_text("x\n1\n")
    assert compare_results(a, b) == [f"profiles/extra.csv: only in {b}",
                                     "profiles/p.parquet: column k differs",
                                     "profiles/summary.csv: column sse_profile differs"]
    assert compare_results(a, b, files=["profiles/row.json", "profiles/extra.csv"]) == [
        f"profiles/extra.csv: missing in {a / 'profiles' / 'extra.csv'}"]
