"""Second-order convergence on a smooth problem, and the Darcy (filtration) limit."""

import numpy as np
import pytest

from shockbed import exact, gas
from shockbed.models import euler
from shockbed.scene import Model, Numerics

from helpers.grids import centres


def _entropy_wave_error(n, limiter):
    """A smooth density pulse advected at u = 1 (p = 1): exact solution is a translation."""
    dx, x = centres(n, 1.0)
    profile = lambda s: 1.0 + 0.5 * np.exp(-((s - 0.3) / 0.06) ** 2)
    result = euler.run(profile(x), np.ones(n), np.ones(n), dx, 0.4, bc_left="transmissive",
                       r_gas=1.0, numerics=Numerics(limiter=limiter))
    return np.mean(np.abs(result.rho - profile(x - 0.4)))


@pytest.mark.parametrize("limiter", ["vanleer", "mc"])
def test_smooth_problem_converges_at_second_order(limiter):
    errors = np.array([_entropy_wave_error(n, limiter) for n in (200, 400, 800, 1600)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders >= 1.8), orders


def test_first_order_scheme_converges_at_first_order():
    def err(n):
        dx, x = centres(n, 1.0)
        profile = lambda s: 1.0 + 0.5 * np.exp(-((s - 0.3) / 0.06) ** 2)
        r = euler.run(profile(x), np.ones(n), np.ones(n), dx, 0.4, bc_left="transmissive",
                      r_gas=1.0, numerics=Numerics(order=1))
        return np.mean(np.abs(r.rho - profile(x - 0.4)))
    e = np.array([err(n) for n in (800, 1600, 3200)])
    orders = np.log2(e[:-1] / e[1:])
    assert np.all((orders > 0.8) & (orders < 1.2)), orders


def _darcy_run(t_end):
    """A long N4-like layer filling the domain, end-wall at x = 0, 2 % pressure step at x = L."""
    n, length = 500, 0.5
    dx, x = centres(n, length)
    eps, d, p0, dp, t0 = 0.4, 0.45e-3, 1.0e5, 2.0e3, 293.0
    rho0 = p0 / (gas.R_AIR * t0)
    result = euler.run(np.full(n, rho0), np.zeros(n), np.full(n, p0), dx, t_end,
                       porous=euler.Porous(n, eps, d, 1.0e6),
                       model=Model(drag="darcy", heat_exchange="none"),
                       bc_left="wall", bc_right="reservoir",
                       reservoir=((p0 + dp) / (gas.R_AIR * t0), p0 + dp))
    f = d ** 2 * eps ** 3 / (180.0 * (1.0 - eps) ** 2)        # Carman-Kozeny, A = 180
    diffusivity = exact.filtration_diffusivity(f, p0, eps, float(gas.viscosity(t0)))
    return result, length - x, p0, dp, diffusivity


def test_darcy_limit_matches_linear_adiabatic_filtration():
    # drag relaxation time rho f/(eps mu) ~ 30 us: long passed at 2 ms
    result, depth, p0, dp, d_iso = _darcy_run(2.0e-3)
    # no heat exchange: the gas is compressed adiabatically, D = gamma f p0/(eps mu)
    adiabatic = exact.darcy_filtration(depth, 2.0e-3, p0, dp, gas.GAMMA * d_iso)
    isothermal = exact.darcy_filtration(depth, 2.0e-3, p0, dp, d_iso)
    assert np.max(np.abs(result.p - adiabatic)) < 0.01 * dp
    # the comparison can tell the two: the isothermal diffusivity is clearly wrong here
    assert np.max(np.abs(result.p - isothermal)) > 0.05 * dp
    # and the front has not reached the end-wall: the semi-infinite solution applies
    assert result.p[0] - p0 < 1e-3 * dp


def test_ssprk2_time_integration_is_second_order_too():
    def err(n):
        dx, x = centres(n, 1.0)
        profile = lambda s: 1.0 + 0.5 * np.exp(-((s - 0.3) / 0.06) ** 2)
        r = euler.run(profile(x), np.ones(n), np.ones(n), dx, 0.4, bc_left="transmissive",
                      r_gas=1.0, numerics=Numerics(time_integration="ssprk2", cfl=0.5))
        return np.mean(np.abs(r.rho - profile(x - 0.4)))
    # limited slopes clip the pulse's peak on coarse grids: the order settles from 400 cells on
    e = np.array([err(n) for n in (400, 800, 1600, 3200)])
    assert np.all(np.log2(e[:-1] / e[1:]) >= 1.8)
