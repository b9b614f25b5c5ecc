"""Compare two results/ trees: the same Parquet files, with identical contents.

    python tests/slurm/compare.py LOCAL/results SLURM/results

Every ``*.parquet`` under either tree (50 Hz trials and the synthetic ground
truth) must exist in both, with equal schema metadata and values (exact); the
raw CSVs the generator wrote must be byte-identical. Exit status 0 when the
trees agree, 1 otherwise (each difference printed).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pyarrow.parquet as pq

PATTERNS = {"parquet": "**/*.parquet", "raw csv": "synthetic/*/raw/*/*.csv"}


def differences(left: Path, right: Path) -> list[str]:
    problems = []
    for kind, pattern in PATTERNS.items():
        a = {p.relative_to(left) for p in left.glob(pattern)}
        b = {p.relative_to(right) for p in right.glob(pattern)}
        if not a and not b:
            problems.append(f"no {kind} files under {left} or {right}")
        for rel in sorted(a ^ b):
            problems.append(f"{rel}: only in {left if rel in a else right}")
        for rel in sorted(a & b):
            if kind == "raw csv":
                if (left / rel).read_bytes() != (right / rel).read_bytes():
                    problems.append(f"{rel}: raw CSV bytes differ")
                continue
            ta, tb = pq.read_table(left / rel), pq.read_table(right / rel)
            if ta.schema.metadata != tb.schema.metadata:
                problems.append(f"{rel}: schema metadata differs")
            if not ta.equals(tb):
                problems.append(f"{rel}: contents differ")
    return problems


def main(argv: list[str]) -> int:
    left, right = Path(argv[0]), Path(argv[1])
    problems = differences(left, right)
    for line in problems:
        print(f"compare: {line}")
    if not problems:
        n = len(list(left.glob(PATTERNS["parquet"])))
        print(f"compare: {n} Parquet files and their raw CSVs identical in {left} and {right}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
