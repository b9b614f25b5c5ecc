"""Fixtures of the fit tests."""

from __future__ import annotations

import pytest
from known_trials import BODY

from humanjoint.nmm import NMMParams


@pytest.fixture
def start():
    """Where the fitting stages start: docs/model.md defaults at the subject's size."""
    return NMMParams(**BODY)
