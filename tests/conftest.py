"""Shared fixtures: the paper's parameter set and a factory for small structures."""

from __future__ import annotations

import pytest

from wheelhop.model.parameters import Parameters


@pytest.fixture(scope="session")
def paper() -> Parameters:
    """Section 4's data (Table 1's case) with rho = 2400 kg/m^3."""
    return Parameters()
