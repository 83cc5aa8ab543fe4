"""Shared fixtures of the verification tests (plain helpers are in ``helpers/``)."""

import pytest

from shockbed import gas


@pytest.fixture(scope="session")
def air():
    """Ambient and shocked states of the paper's scene (Ms = 1.3, 1 bar, 293 K)."""
    s1 = gas.GasState(p=1.0e5, T=293.0)
    s2 = gas.normal_shock(1.3, s1.p, s1.T)
    s5, w_reflected, _ = gas.reflected_shock(1.3, s1.p, s1.T)
    return {"s1": s1, "s2": s2, "s5": s5, "w_reflected": w_reflected}
