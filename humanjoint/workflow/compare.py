"""Compare two ``results/`` trees: the same tables with the same numbers (reproducibility checks).

    python -m humanjoint.compare LEFT/results RIGHT/results

Every CSV, Parquet and JSON result under either tree must exist in both and
hold identical values -- exactly, NaN equal to NaN -- except the columns that
record how long a computation took (:data:`TIMING_COLUMNS`). The folders of
run records (:data:`RUN_RECORDS`: wall times, logs) and hidden files are not
results and are skipped. Exit status 0 when the trees agree, 1 otherwise (each
difference printed). Used by the determinism, isolation and interruption
tests (``tests/workflow/test_reliability.py``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

#: Columns (and JSON keys) that time a computation instead of recording its result.
TIMING_COLUMNS = ("seconds",)
#: Folders of ``results/`` holding records of a run, not results of it.
RUN_RECORDS = ("benchmarks", "logs")
#: Result files compared.
SUFFIXES = (".csv", ".parquet", ".json")


def result_files(root) -> set[str]:
    """Relative paths of the result tables under ``root``."""
    root = Path(root)
    files = set()
    for path in root.rglob("*"):
        rel = path.relative_to(root)
        if path.suffix in SUFFIXES and path.is_file() and rel.parts[0] not in RUN_RECORDS \
                and not any(part.startswith(".") for part in rel.parts):
            files.add(rel.as_posix())
    return files


def _csv_difference(a: Path, b: Path, timing) -> str | None:
    import pandas as pd

    if a.read_bytes() == b.read_bytes():
        return None
    fa, fb = pd.read_csv(a), pd.read_csv(b)
    if list(fa.columns) != list(fb.columns):
        return f"columns differ: {list(fa.columns)} vs {list(fb.columns)}"
    if len(fa) != len(fb):
        return f"{len(fa)} rows vs {len(fb)}"
    for column in fa.columns:
        if column not in timing and not fa[column].equals(fb[column]):
            return f"column {column} differs"
    return None


def _parquet_difference(a: Path, b: Path, timing) -> str | None:
    import pyarrow.parquet as pq

    ta, tb = pq.read_table(a), pq.read_table(b)
    if ta.schema.metadata != tb.schema.metadata:
        return "schema metadata differs"
    if ta.column_names != tb.column_names:
        return f"columns differ: {ta.column_names} vs {tb.column_names}"
    for column in ta.column_names:
        if column not in timing and not ta.column(column).equals(tb.column(column)):
            return f"column {column} differs"
    return None


def _json_difference(a: Path, b: Path, timing) -> str | None:
    ja, jb = json.loads(a.read_text()), json.loads(b.read_text())
    if isinstance(ja, dict) and isinstance(jb, dict):
        ja = {k: v for k, v in ja.items() if k not in timing}
        jb = {k: v for k, v in jb.items() if k not in timing}
    # json.loads reads NaN as float('nan'), which is not equal to itself: compare the text
    if json.dumps(ja, sort_keys=True) != json.dumps(jb, sort_keys=True):
        return "values differ"
    return None


DIFFERENCE = {".csv": _csv_difference, ".parquet": _parquet_difference, ".json": _json_difference}


def compare_results(left, right, files=None, timing=TIMING_COLUMNS) -> list[str]:
    """Differences between two results trees, one line each (empty when they agree).

    Parameters
    ----------
    left, right : path
        Two ``results/`` folders.
    files : iterable of str, optional
        Relative paths to compare (each must exist in both); default every
        result file of either tree (:func:`result_files`), where a file in
        only one tree is a difference.
    timing : tuple of str
        Columns and JSON keys left out of the comparison.
    """
    left, right = Path(left), Path(right)
    if files is None:
        a, b = result_files(left), result_files(right)
        problems = [f"{rel}: only in {left if rel in a else right}" for rel in sorted(a ^ b)]
        files = sorted(a & b)
    else:
        problems = []
    for rel in files:
        pa, pb = left / rel, right / rel
        missing = [str(p) for p in (pa, pb) if not p.is_file()]
        if missing:
            problems.append(f"{rel}: missing in {', '.join(missing)}")
            continue
        difference = DIFFERENCE[pa.suffix](pa, pb, timing)
        if difference:
            problems.append(f"{rel}: {difference}")
    return problems


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    problems = compare_results(*argv)
    for line in problems:
        print(f"compare: {line}")
    if not problems:
        print(f"compare: {len(result_files(argv[0]))} result files identical in {argv[0]} and {argv[1]}")
    return 1 if problems else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main(sys.argv[1:]))
