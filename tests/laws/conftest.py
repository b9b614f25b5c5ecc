"""Fixtures of the law tests: trials whose stiffness follows a known law exactly."""

from __future__ import annotations

import pytest
from known_laws import KNOWN_LAW, law_trial
from known_trials import BODY

from humanjoint.nmm import NMMParams, StiffnessLaw


@pytest.fixture
def params():
    return NMMParams(**BODY)


@pytest.fixture
def known_law():
    return StiffnessLaw.from_dict(KNOWN_LAW)


@pytest.fixture
def known_trial(multisine_20s, known_law, params):
    _, D, dD, ddD = multisine_20s
    return law_trial(known_law, D, dD, ddD, params)
