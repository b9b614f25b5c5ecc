"""Numerical failure of the profile stage is data: a status through the summary and the figures.

A solve stopped by its iteration limit (``not_converged``), a final profile whose
simulation leaves the angle range (``diverged``) and a start that already
diverges (``failed``) each finish the job with a row whose status says so and
no score; Figs 4.1 and 4.2 draw the method faint with its status in the legend.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from known_trials import save_trial

from humanjoint import status as st
from humanjoint.figures import ch4
from humanjoint.fit.profiles import FullTrialOptimizer, ProfileConstraints
from humanjoint.fit.profiles import stage as stage_module
from humanjoint.fit.profiles.stage import SUMMARY_COLUMNS, run_profile, write_summary
from humanjoint.io.trial import Trial
from humanjoint.nmm import NMMParams, simulate

P = NMMParams(height_m=1.7, mass_kg=68)


class DivergingOptimizer(FullTrialOptimizer):
    """Ends its solve 'converged' on a profile the NMM cannot follow (k at its lower bound)."""

    def _solve(self, problem):
        problem.k[:] = self.constraints.k_min
        return 1, True, "forced to the lower stiffness bound"


@pytest.fixture
def trial_files(tmp_path):
    t = np.arange(200) * 0.02
    D = 1.2 * np.sin(2 * np.pi * 0.5 * t) * np.sin(2 * np.pi * 0.13 * t)
    res = simulate(P, D, stiffness=2.0 + np.sin(t), damping=0.3)
    trial = Trial(t=t, theta=res.theta, omega=res.omega, alpha=res.alpha, D=D, dD=np.gradient(D, 0.02),
                  ddD=np.zeros_like(D), target=np.zeros_like(D), subject="F1", task="disturbance", number=1,
                  synthetic=True)
    save_trial(trial, tmp_path / "trial01.parquet")
    P.save(tmp_path / "F1_nmm.json")
    pd.DataFrame([{"subject": "F1", "task": "disturbance", "trial": 1, "K": 2.0, "B": 0.3, "sse": 0.01,
                   "status": st.OK}]).to_csv(tmp_path / "F1.csv", index=False)
    return tmp_path


CASES = {
    # method, constraints, solver: what makes the solve end this way
    st.NOT_CONVERGED: ("full", ProfileConstraints(), {"max_iter": 1}),
    st.DIVERGED: ("diverging", ProfileConstraints(k_min=-50.0), {}),
    st.FAILED: ("interval", ProfileConstraints(k_min=-50.0, k_max=-40.0), {}),
    st.OK: ("interval", ProfileConstraints(), {}),
}


@pytest.fixture
def profiles(trial_files, monkeypatch):
    monkeypatch.setitem(stage_module.METHODS, "diverging", DivergingOptimizer)
    rows, files = [], {}
    for status, (method, constraints, solver) in CASES.items():
        out = trial_files / f"trial01.{status}.parquet"
        row = run_profile(trial_files / "trial01.parquet", trial_files / "F1_nmm.json", trial_files / "F1.csv",
                          method, constraints, out, trial_files / f"{status}.json", solver=solver)
        rows.append(trial_files / f"{status}.json")
        files[status] = out
        assert row["status"] == status, row["message"]
    return rows, files


def test_each_failure_keeps_its_row_and_no_score(profiles, tmp_path):
    rows, _ = profiles
    table = write_summary(rows, tmp_path / "summary.csv")
    stored = pd.read_csv(tmp_path / "summary.csv")
    assert list(stored.columns) == list(SUMMARY_COLUMNS)
    assert sorted(stored.status) == sorted(CASES)
    assert st.check_table(stored, st.STATUS_TABLES["profiles/summary.csv"], "summary.csv") == []
    failed = stored[stored.status != st.OK]
    assert failed.sse_profile.isna().all() and failed.ratio.isna().all()
    assert (failed.sse_const == 0.01).all()  # the constant fit it started from is still a result
    ok = stored[stored.status == st.OK].iloc[0]
    assert 0 < ok.sse_profile < 0.01 and np.isfinite(ok.ratio)
    assert "diverge" in stored.set_index("status").loc[st.FAILED, "message"]
    assert len(table) == len(CASES)


def test_the_check_catches_a_score_on_a_failed_row():
    frame = pd.DataFrame({"status": ["ok", "diverged", "exploded"], "sse": [1.0, 2.0, np.nan]})
    problems = st.check_table(frame, ("sse",), "t.csv")
    assert problems == ["t.csv: status exploded not among " + ", ".join(st.ALL), "t.csv: 1 row(s) not ok carry a sse"]


def _legend(monkeypatch, draw) -> list[str]:
    captured = {}
    monkeypatch.setattr(ch4, "save", lambda fig, path: captured.setdefault("fig", fig))
    draw()
    ax = captured["fig"].axes[0]
    return [t.get_text() for t in ax.get_legend().get_texts()], ax


@pytest.mark.parametrize("status", [st.NOT_CONVERGED, st.DIVERGED, st.FAILED])
def test_figures_draw_a_failed_method_as_failed(profiles, monkeypatch, tmp_path, status):
    _, files = profiles
    shown = {"interval": files[st.OK], "full": files[status]}
    labels, _ = _legend(monkeypatch, lambda: ch4.fig4_1(shown, tmp_path / "fig4_1.png"))
    assert any(f"[{status}]" in label for label in labels), labels
    labels, ax = _legend(monkeypatch, lambda: ch4.fig4_2(shown, tmp_path / "fig4_2.png"))
    assert any(f"[{status}: no SSE]" in label for label in labels), labels
    assert sum("SSE" in label and "no SSE" not in label for label in labels) == 1  # only the ok one is scored
    data = np.degrees(pd.read_parquet(files[st.OK]).theta_data)
    low, high = ax.get_ylim()
    assert low < data.min() and high > data.max() and high - low < 2 * np.ptp(data) + 2
