"""Thesis Tables 5.1-5.5 from the models' results (``results/tables/table5_{1..5}.csv`` and ``.md``).

* 5.1 -- the models and their training trials, with the improvement each
  gives on them and on the other trials (thesis numbers beside, where the
  model plays a thesis role);
* 5.2, 5.3, 5.4 -- the coefficients of the models in the roles Model 1,
  Model 2 and Combined (config ``laws.thesis_models``), SI units;
* 5.5 -- the three side by side, with the thesis's published coefficients as
  printed (read as degree-based, docs/model.md, "Degree and SI regressors") and converted to SI.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd

from ..nmm.law import canonical, parse_term, term_unit
from . import thesis


def _fmt(value, digits: int = 4) -> str:
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{float(value):.{digits}g}"


def markdown(table: pd.DataFrame, title: str, notes: Sequence[str] = ()) -> str:
    """A table as GitHub Markdown with a title line and notes below."""
    head = "| " + " | ".join(map(str, table.columns)) + " |"
    rule = "|" + "|".join("---" for _ in table.columns) + "|"
    body = ["| " + " | ".join(_fmt(v) for v in row) + " |" for row in table.itertuples(index=False)]
    text = [f"**{title}**", "", head, rule, *body]
    for note in notes:
        text += ["", note]
    return "\n".join(text) + "\n"


def _train_text(train: Sequence[Mapping]) -> str:
    by_subject: dict[str, list[int]] = {}
    for ref in train:
        by_subject.setdefault(ref["subject"], []).append(int(ref["trial"]))
    return "; ".join(f"{s} trial{'s' if len(n) > 1 else ''} {', '.join(map(str, n))}" for s, n in by_subject.items())


def table5_1(models: Mapping[str, Sequence[Mapping]], roles: Mapping[str, str], fits: Mapping[str, dict],
             performance: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Table 5.1: one row per model."""
    role_of = {model: role for role, model in roles.items()}
    rows = []
    for name, train in models.items():
        perf = performance[name]
        train_rows = perf[perf.train]
        subjects = {ref["subject"] for ref in train}
        other = perf[~perf.train & perf.subject.isin(subjects)]
        role = role_of.get(name)
        thesis_improvement = thesis.IMPROVEMENT.get(role, {}) if role else {}
        rows.append({
            "model": name,
            "thesis_model": thesis.TABLE_5_1[role]["label"] if role else "",
            "training_trials": _train_text(train),
            "n_terms": len(fits[name]["terms"]),
            "status": fits[name]["status"],
            "improvement_train": "; ".join(f"{r.subject} trial {int(r.trial)}: {_fmt(r.improvement, 3)}"
                                           for r in train_rows.itertuples()),
            "improvement_other_median": float(other.improvement.median()) if len(other) else np.nan,
            "n_other": len(other),
            "thesis_improvement_train": "; ".join(f"subject {thesis.TABLE_5_1[role]['subject']} trial {n}: {v:.2f}"
                                                  for n, v in thesis_improvement.items()),
        })
    return pd.DataFrame(rows)


def _se_method(coefficients: pd.DataFrame) -> str:
    """The standard-error method of a coefficients.csv (``iid`` for one written before the column existed)."""
    if "se_method" in coefficients and coefficients.se_method.notna().any():
        return str(coefficients.se_method.dropna().iloc[0])
    return "iid"


def coefficient_role_table(coefficients: pd.DataFrame) -> pd.DataFrame:
    """Tables 5.2-5.4: one model's terms, SI coefficients with standard errors and units."""
    return pd.DataFrame({
        "term": coefficients.term,
        "coefficient": coefficients.coefficient,
        "stderr": coefficients.stderr,
        "unit": coefficients.unit,
        "drop_cost": coefficients.drop_cost,
    })


def table5_5(coefficients: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """Table 5.5: our coefficients per role (SI) beside the thesis's, as printed and in SI.

    ``coefficients`` maps a role (``model1``, ``model2``, ``combined``) to its
    model's ``coefficients.csv``; a role without a model gets empty columns.
    """
    thesis_si = {role: thesis.thesis_law(role, si=True).to_dict() for role in thesis.ROLES}
    ours = {role: dict(zip(frame.term, frame.coefficient)) for role, frame in coefficients.items()}
    terms = list(thesis.TABLE_5_5)
    for values in ours.values():
        terms += [t for t in values if t not in terms]
    rows = []
    for term in terms:
        printed_unit, printed = thesis.TABLE_5_5.get(term, ("", {}))
        row = {"term": canonical(term), "unit_si": term_unit(parse_term(term))}
        for role in thesis.ROLES:
            row[f"{role}_si"] = ours.get(role, {}).get(term, 0.0 if role in ours else np.nan)
        for role in thesis.ROLES:
            row[f"thesis_{role}_printed"] = printed.get(role, 0.0)
        row["thesis_unit_printed"] = printed_unit
        for role in thesis.ROLES:
            row[f"thesis_{role}_si"] = thesis_si[role].get(term, 0.0)
        rows.append(row)
    return pd.DataFrame(rows)


TABLE5_5_NOTES = (
    "Our coefficients (`*_si`) are in SI units (`unit_si`; k in N m/rad, angles in rad). The thesis's are given "
    "as printed in its Table 5.5 (`thesis_*_printed`, with the unit it printed) and converted to SI "
    "(`thesis_*_si`) reading them as degree-based (theta, omega, alpha in deg, deg/s, deg/s^2; docs/model.md "
    "\"Units\"). 0 = term not in that model.",
    "Read that way, the thesis's Combined law diverges in this pipeline's NMM (docs/model.md); its coefficients are "
    "shown for comparison, not used.",
)
SYNTHETIC_NOTE = ("**The data are synthetic**: generated by the workflow from a written ground truth "
                  "(config/config.yaml), not measured on a person.")


def law_tables(models: Mapping[str, Sequence[Mapping]], roles: Mapping[str, str], coefficients: Mapping,
               performance: Mapping, fits: Mapping, keys: Sequence[str],
               synthetic: bool = True) -> dict[str, tuple[pd.DataFrame, str]]:
    """Tables 5.1-5.5 named in ``keys`` (``table5_N``), each as (table, its Markdown with title and notes).

    ``coefficients`` and ``performance`` map a model to its ``coefficients.csv`` and
    ``performance.csv`` tables, ``fits`` to its ``fit.json``. ``synthetic``: some
    model is trained on a synthetic subject (the Markdown says so).
    """
    tables: dict[str, tuple[pd.DataFrame, str]] = {}
    synthetic_note = SYNTHETIC_NOTE if synthetic else "Data: measured trials (config subjects with raw_dir)."

    def put(key, table, title, notes):
        tables[key] = (table, markdown(table, title, notes))

    if "table5_1" in keys:
        put("table5_1", table5_1(models, roles, fits, performance), "Table 5.1: Predictive stiffness models",
            ("improvement = 1 - SSE_law / SSE_const, SSE_const from the trial's own optimized constant "
             "stiffness (thesis Section 5.4); `improvement_other_median`: the training subjects' other "
             "disturbance trials.", synthetic_note))
    for role, number in thesis.ROLE_TABLE.items():
        key = f"table5_{number.split('.')[1]}"
        if key in keys and role in roles:
            model = roles[role]
            put(key, coefficient_role_table(coefficients[model]), f"Table {number}: {thesis.TABLE_5_1[role]['label']} "
                f"(model `{model}`, {_train_text(models[model])}), SI units",
                (f"`stderr`: standard error of the closed-loop refit by the {_se_method(coefficients[model])} "
                 "method (docs/methods/standard-errors.md). `drop_cost`: mean relative SSE increase over the training "
                 "trials when the term is dropped and the rest refitted (Eq. 5.2; kept terms cost >= 3 %).",
                 f"Status of the law on its training trials: {fits[model]['status']}.", synthetic_note))
    if "table5_5" in keys:
        put("table5_5", table5_5({role: coefficients[model] for role, model in roles.items()}),
            "Table 5.5: Comparison of predictive model coefficients", (*TABLE5_5_NOTES, synthetic_note))
    return tables
