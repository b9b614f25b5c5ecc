"""controller.csv says which constants the last joint refit confirmed (humanjoint/laws/evaluate.py)."""

from types import SimpleNamespace

import numpy as np

from humanjoint import status as st
from humanjoint.laws.evaluate import controller_table
from humanjoint.nmm import NMMParams

ROWS = [{"constant": "B0", "chosen": True, "status": st.OK},
        {"constant": "G", "chosen": False, "status": st.NOT_IDENTIFIABLE}]


def _fit(status, params=None):
    joint = SimpleNamespace(status=status, values={"B0": 0.31}, stderr={"B0": 0.004})
    return SimpleNamespace(joint=joint, controller_rows=ROWS, params=params)


def test_an_ok_joint_refit_gives_its_values_and_errors():
    table = controller_table(_fit(st.OK, NMMParams().replace(B0=0.31)), "S9", NMMParams())
    b0, g = table.iloc[0], table.iloc[1]
    assert (b0.value, b0.stderr, b0.status) == (0.31, 0.004, st.OK)
    assert np.isnan(g.value) and g.status == st.NOT_IDENTIFIABLE and g.start == NMMParams().G


def test_a_last_refit_that_is_not_ok_flags_the_constants_kept_from_before():
    kept = NMMParams().replace(B0=0.29)  # the constants the cut law was fitted with
    table = controller_table(_fit(st.PINNED, kept), "S9", NMMParams())
    b0 = table.iloc[0]
    assert b0.value == 0.29 and np.isnan(b0.stderr) and b0.status == st.PINNED
    assert table.iloc[1].status == st.NOT_IDENTIFIABLE  # not freed: the check's verdict stays


def test_a_cut_law_that_is_not_ok_flags_the_constants_of_the_first_joint_refit():
    """The first joint refit was ok, the cut law is not (no second joint refit): the kept values, its status."""
    kept = NMMParams().replace(B0=0.29)
    fit = SimpleNamespace(joint=None, controller_rows=ROWS, params=kept, final=SimpleNamespace(status=st.PINNED))
    b0 = controller_table(fit, "S9", NMMParams()).iloc[0]
    assert b0.value == 0.29 and np.isnan(b0.stderr) and b0.status == st.PINNED
