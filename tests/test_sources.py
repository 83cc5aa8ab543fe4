"""Split source integrators against the exact ODE solutions."""

import math

import numpy as np
import pytest

from shockbed.numerics.sources import (SOURCES_EXACT, SOURCES_EXPLICIT, drag_velocity,
                                       exchange_temperatures, heat_conductance, log_viscosity)


def _reference_drag(u0, alpha, beta, t, steps=200_000):
    """Classical RK4 with a tiny step: an independent solution of du/dt = -a u - b|u|u."""
    h = t / steps
    u = u0
    f = lambda v: -alpha * v - beta * abs(v) * v
    for _ in range(steps):
        k1 = f(u)
        k2 = f(u + 0.5 * h * k1)
        k3 = f(u + 0.5 * h * k2)
        k4 = f(u + h * k3)
        u += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return u


@pytest.mark.parametrize("u0", [150.0, -80.0])
@pytest.mark.parametrize("alpha,beta", [(2.0e4, 3.0e3), (0.0, 3.0e3), (5.0e4, 0.0)])
def test_exact_drag_matches_the_ode(u0, alpha, beta):
    t = 2.0e-4
    exact = drag_velocity(u0, alpha, beta, t, SOURCES_EXACT)
    assert exact == pytest.approx(_reference_drag(u0, alpha, beta, t, 20_000), rel=1e-9)


def test_exact_drag_is_bounded_for_any_step_and_explicit_is_not():
    alpha, beta, u0 = 2.0e4, 3.0e3, 150.0
    for dt in np.logspace(-7, 0, 15):
        u = drag_velocity(u0, alpha, beta, dt, SOURCES_EXACT)
        assert 0.0 <= u <= u0            # monotone decay, no sign change
    # forward Euler changes sign once dt (alpha + beta |u|) > 1
    dt = 2.0 / (alpha + beta * u0)
    assert drag_velocity(u0, alpha, beta, dt, SOURCES_EXPLICIT) < 0.0


def test_exact_drag_composes_like_the_ode_flow():
    alpha, beta, u0 = 3.0e4, 2.0e3, 120.0
    once = drag_velocity(u0, alpha, beta, 1e-4, SOURCES_EXACT)
    twice = drag_velocity(drag_velocity(u0, alpha, beta, 5e-5, SOURCES_EXACT), alpha, beta, 5e-5, SOURCES_EXACT)
    assert once == pytest.approx(twice, rel=1e-13)


def test_heat_exchange_relaxes_to_a_common_temperature_and_conserves_energy():
    cg, cs, k = 2.0e3, 3.0e6, 5.0e6
    tg, tp = 400.0, 293.0
    total = cg * tg + cs * tp
    t_eq = total / (cg + cs)
    rate = k * (1 / cg + 1 / cs)
    for dt in (1e-6, 1e-4, 1e-2, 10.0):
        g, s = exchange_temperatures(tg, tp, cg, cs, k, dt, SOURCES_EXACT)
        assert cg * g + cs * s == pytest.approx(total, rel=1e-14)
        assert (tp - tg) * math.exp(-rate * dt) == pytest.approx(s - g, rel=1e-9, abs=1e-9)
        assert min(tg, tp) <= g <= max(tg, tp)
    g, s = exchange_temperatures(tg, tp, cg, cs, k, 10.0, SOURCES_EXACT)
    assert g == pytest.approx(t_eq, rel=1e-12) and s == pytest.approx(t_eq, rel=1e-12)
    # forward Euler overshoots the equilibrium once dt * rate > 1
    g, s = exchange_temperatures(tg, tp, cg, cs, k, 2.5 / rate, SOURCES_EXPLICIT)
    assert g < t_eq


def test_colburn_conductance_follows_the_printed_correlation():
    rho, u, T, eps, d, cp, k = 2.0, 40.0, 330.0, 0.4, 1.0e-3, 1004.7, 2.532e-2
    mu = 1.71e-5 * (T / 273.0) ** 0.73
    assert math.exp(log_viscosity(T)) == pytest.approx(mu, rel=1e-13)
    g = rho * eps * u
    re_j = g * d / (6 * (1 - eps) * mu)
    j = 0.91 * re_j ** -0.51 if re_j < 50 else 0.61 * re_j ** -0.41
    h = j * cp * g * (cp * mu / k) ** (-2.0 / 3.0)
    assert heat_conductance(rho, u, log_viscosity(T), eps, d, cp, k) == pytest.approx(h * 6 * (1 - eps) / d, rel=1e-12)
    assert heat_conductance(rho, 0.0, log_viscosity(T), eps, d, cp, k) == 0.0
