"""The joint controller identification (``profiles.controller: joint``) on a build's ingested trials.

``python -m humanjoint.benchmark.controller RESULTS_DIR SUBJECT [KEY=VALUE ...] [--config EXTRA.yaml ...] [-v]``
runs :func:`humanjoint.workflow.stages.controller.write_joint_controller` on ``RESULTS_DIR/trials/SUBJECT``
with its step constants and per-trial constant fits (``RESULTS_DIR/constant``), the profile settings of
config/config.yaml (plus each ``--config`` file, merged as Snakemake merges them) and
``profiles.controller_joint`` with each ``KEY=VALUE`` (YAML values) over it, and prints one line: the held-out
disturbance SSE of the step constants and of the constants kept [rad^2], the round kept, the step SSE (the guard's step trials) of
both, the time taken, then each controller constant step -> joint (truth, for a synthetic subject) and
the products G*Kp, G*Ki, G*Kd the loop sees
(docs/methods/controller.md). The rounds' table and constants go to a temporary directory.
"""

from __future__ import annotations

import logging
import sys
import tempfile
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[2]


def _merge(base: dict, extra: dict) -> dict:
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value
    return base


def run(results: Path, subject: str, overrides: dict, configs: list[Path]) -> str:
    from ..nmm import NMMParams
    from ..paradigms.nmm.controller import REPORTED
    from ..workflow import plan as hj_plan
    from ..workflow.stages.controller import write_joint_controller

    cfg = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    for extra in configs:
        _merge(cfg, yaml.safe_load(Path(extra).read_text()))
    plan = hj_plan.load(cfg, REPO / "workflow" / "schemas" / "config.schema.yaml")  # checked as the build plans it
    joint = {**plan.controller_params(), **overrides}
    trials = sorted((results / "trials" / subject / "disturbance").glob("trial*.parquet"))
    trials += sorted((results / "trials" / subject / "step").glob("trial*.parquet"))
    log = logging.getLogger(f"joint.{subject}")
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        table = write_joint_controller(trials, results / "constant" / f"{subject}_nmm.json",
                                       results / "constant" / f"{subject}.csv", plan.profile_params(), joint,
                                       Path(tmp) / "c.json", Path(tmp) / "c.csv", bounds=cfg["constant"]["bounds"],
                                       log=log)
        seconds = time.perf_counter() - t0
    best = table[table["kept"]].iloc[0]
    first = table.iloc[0]
    entry = cfg["subjects"][subject]
    truth = NMMParams(**entry["synthetic"]["nmm"]) if "synthetic" in entry else None
    constants = " ".join(f"{k} {first[k]:.3g}->{best[k]:.3g}" + (f" ({getattr(truth, k):.3g})" if truth else "")
                         for k in REPORTED)
    # G scales Kp, Ki, Kd together: the loop sees the products
    constants += "".join(f" G*{k} {first['G'] * first[k]:.3g}->{best['G'] * best[k]:.3g}"
                         + (f" ({truth.G * getattr(truth, k):.3g})" if truth else "") for k in ("Kp", "Ki", "Kd"))
    notes = " ".join(f"r{int(r['round'])}:{r['hold'] or '-'}{'[retried ' + r['retried'] + ']' if r['retried'] else ''}"
                     f"{'[left out ' + r['left_out'] + ']' if r['left_out'] else ''}" for _, r in table.iterrows()
                     if r["round"] > 0)
    return (f"{subject} {' '.join(f'{k}={v}' for k, v in overrides.items()) or 'config'}: held-out SSE "
            f"{first['heldout_sse']:.3g} -> {best['heldout_sse']:.3g} (round {int(best['round'])} of "
            f"{len(table) - 1}), step SSE "
            f"{(format(first['step_sse'], '.3g') + ' -> ' + format(best['step_sse'], '.3g')) if first['step_trials'] else 'none (no guard)'}, "
            f"{seconds:.0f} s; {notes}\n  {constants}")


def main(argv: list[str]) -> None:
    configs, rest, verbose = [], [], "-v" in argv
    args = iter(a for a in argv if a != "-v")
    for arg in args:
        if arg == "--config":
            configs.append(Path(next(args)))
        else:
            rest.append(arg)
    if len(rest) < 2:
        raise SystemExit(__doc__)
    results, subject = Path(rest[0]), rest[1]
    overrides = {}
    for item in rest[2:]:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"{item!r}: give KEY=VALUE (a profiles.controller_joint setting)")
        overrides[key] = yaml.safe_load(value)
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, format="%(message)s")
    print(run(results, subject, overrides, configs), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
