"""Tests for shockbed.gas: reference shock states and Rankine-Hugoniot checks."""

import math

import numpy as np
import pytest

from shockbed import gas
from shockbed.gas import GAMMA, R_AIR, GasState, normal_shock, reflected_shock

MS, P1, T1 = 1.3, 1.0e5, 293.0


def energy_flux_terms(rho, v, p):
    """Mass, momentum and total-enthalpy fluxes in a frame where the gas moves at v."""
    h = GAMMA / (GAMMA - 1.0) * p / rho
    return rho * v, rho * v * v + p, h + 0.5 * v * v


def assert_rankine_hugoniot(rho_a, v_a, p_a, rho_b, v_b, p_b):
    for fa, fb in zip(energy_flux_terms(rho_a, v_a, p_a), energy_flux_terms(rho_b, v_b, p_b)):
        assert fb == pytest.approx(fa, rel=1e-10)


def test_constants():
    assert gas.CP_AIR == pytest.approx(GAMMA * R_AIR / (GAMMA - 1.0), rel=1e-15)
    assert gas.CP_AIR - gas.CV_AIR == pytest.approx(R_AIR, rel=1e-12)
    assert gas.K_AIR == 2.532e-2
    assert gas.PR == pytest.approx(gas.CP_AIR * 1.71e-5 * (293 / 273) ** 0.73 / gas.K_AIR, rel=1e-12)
    assert 0.70 < gas.PR < 0.73


def test_viscosity_and_sound_speed_vectorised():
    assert gas.viscosity(273.0) == pytest.approx(1.71e-5, rel=1e-14)
    T = np.array([273.0, 293.0, 409.4])
    mu = gas.viscosity(T)
    assert mu.shape == T.shape
    assert mu[1] == pytest.approx(1.71e-5 * (293.0 / 273.0) ** 0.73, rel=1e-14)
    a = gas.sound_speed(T)
    assert a.shape == T.shape
    assert a[1] == pytest.approx(math.sqrt(1.4 * 287.05 * 293.0), rel=1e-14)


def test_gas_state_density():
    s = GasState(p=1.0e5, T=293.0)
    assert s.u == 0.0
    assert s.rho == pytest.approx(1.0e5 / (287.05 * 293.0), rel=1e-14)
    with pytest.raises(Exception):
        s.p = 2.0  # frozen


def test_normal_shock_reference_numbers():
    a1 = float(gas.sound_speed(T1))
    s1 = GasState(P1, T1)
    s2 = normal_shock(MS, P1, T1)
    assert round(a1, 1) == 343.1
    assert round(MS * a1, 1) == 446.1
    assert round(s2.p / P1, 3) == 1.805
    assert round(s2.T, 1) == 348.9
    assert round(s2.rho / s1.rho, 3) == 1.516
    assert round(s2.u, 1) == 151.8
    assert s2.u > 0.0


@pytest.mark.parametrize("ms", [1.01, 1.3, 2.0, 5.0])
def test_normal_shock_rankine_hugoniot(ms):
    s1 = GasState(P1, T1)
    s2 = normal_shock(ms, P1, T1)
    w = ms * s1.a
    # Shock frame: gas enters at w, leaves at w - u2.
    assert_rankine_hugoniot(s1.rho, w, s1.p, s2.rho, w - s2.u, s2.p)
    # Entropy increases across a compression shock.
    assert s2.p / s2.rho**GAMMA > s1.p / s1.rho**GAMMA


def test_reflected_shock_reference_numbers():
    s5, speed, m_r = reflected_shock(MS, P1, T1)
    assert round(s5.p / P1, 3) == 3.108
    assert round(s5.T, 1) == 409.4
    assert round(speed, 1) == 324.7
    assert round(m_r, 3) == 1.272
    assert s5.u == 0.0


@pytest.mark.parametrize("ms", [1.05, 1.3, 2.0, 4.0])
def test_reflected_shock_rest_and_rankine_hugoniot(ms):
    s2 = normal_shock(ms, P1, T1)
    s5, speed, m_r = reflected_shock(ms, P1, T1)
    assert speed > 0.0 and m_r > 1.0
    # Lab frame: state 2 moves towards the wall (-u2), the reflected shock away (+speed);
    # in the shock frame state 2 enters at u2 + speed and the gas leaves at `speed`,
    # i.e. it is at rest in the lab frame.
    assert_rankine_hugoniot(s2.rho, s2.u + speed, s2.p, s5.rho, speed, s5.p)
    assert (s2.u + speed) / s2.a == pytest.approx(m_r, rel=1e-12)


def test_weak_shock_limit():
    s2 = normal_shock(1.0 + 1e-9, P1, T1)
    s5, speed, _ = reflected_shock(1.0 + 1e-6, P1, T1)
    assert s2.p == pytest.approx(P1, rel=1e-7)
    assert s5.p == pytest.approx(P1, rel=1e-4)
    assert speed == pytest.approx(gas.sound_speed(T1), rel=1e-4)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"ms": 1.0}, "ms"),
        ({"ms": 0.5}, "ms"),
        ({"ms": float("nan")}, "ms"),
        ({"p1": 0.0}, "p1"),
        ({"p1": -1.0}, "p1"),
        ({"T1": 0.0}, "T1"),
        ({"T1": -10.0}, "T1"),
    ],
)
@pytest.mark.parametrize("func", [normal_shock, reflected_shock])
def test_invalid_inputs(func, kwargs, name):
    args = {"ms": MS, "p1": P1, "T1": T1, **kwargs}
    with pytest.raises(ValueError, match=name) as info:
        func(**args)
    assert ">" in str(info.value)  # the message states the allowed range
