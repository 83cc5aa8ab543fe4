"""Pure gas against exact solutions: Riemann problems and the rigid-wall reflection."""

import numpy as np
import pytest

from shockbed import exact
from shockbed.models import euler
from shockbed.scene import Numerics

from helpers.grids import centres


def _riemann_l1(n, left, right, t_end, length=1.0, r_gas=1.0, numerics=Numerics()):
    dx, x = centres(n, length)
    x0 = 0.5 * length
    side = x < x0
    result = euler.run(np.where(side, left[0], right[0]), np.where(side, left[1], right[1]),
                       np.where(side, left[2], right[2]), dx, t_end, bc_left="transmissive",
                       numerics=numerics, r_gas=r_gas)
    rho, _, p = exact.sample(left, right, (x - x0) / t_end)
    return np.mean(np.abs(result.rho - rho)) / np.mean(rho), np.mean(np.abs(result.p - p)) / np.mean(p)


def _observed_orders(errors):
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


SOD = ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.2)


@pytest.mark.parametrize("flux", ["hllc", "hll", "rusanov"])
def test_sod_converges_to_exact(flux):
    errors = [_riemann_l1(n, *SOD, numerics=Numerics(flux=flux))[0] for n in (200, 400, 800, 1600)]
    orders = _observed_orders(errors)
    # a solution with a shock and a contact: L1 order between ~0.6 and 1 for TVD schemes
    assert np.all(np.diff(errors) < 0)
    assert 0.6 < orders[-1] < 1.3, orders
    assert errors[-1] < 3e-3


def test_sod_first_order_is_less_accurate():
    second = _riemann_l1(800, *SOD)[0]
    first = _riemann_l1(800, *SOD, numerics=Numerics(order=1))[0]
    assert second < 0.5 * first


def test_incident_shock_ms13_matches_exact(air):
    s1, s2 = air["s1"], air["s2"]
    left = (s2.rho, s2.u, s2.p)          # shocked gas moving into gas at rest
    right = (s1.rho, 0.0, s1.p)
    errors = [_riemann_l1(n, left, right, 1.0e-3, length=1.0, r_gas=287.05)[1] for n in (250, 500, 1000, 2000)]
    orders = _observed_orders(errors)
    assert np.all(np.diff(errors) < 0)
    assert orders[-1] > 0.6, orders
    assert errors[-1] < 2e-3


def test_reflected_shock_pressure_equals_p5(air):
    s1, s2, s5 = air["s1"], air["s2"], air["s5"]
    n, length = 2000, 0.5
    dx, x = centres(n, length)
    shocked = x > 0.1
    result = euler.run(np.where(shocked, s2.rho, s1.rho), np.where(shocked, -s2.u, 0.0),
                       np.where(shocked, s2.p, s1.p), dx, 0.8e-3, r_gas=287.05)
    # the reflected shock left the wall at t = 0.1 m / W; behind it the gas is at rest at p5
    x_reflected = air["w_reflected"] * (0.8e-3 - 0.1 / (1.3 * s1.a))
    behind = x < 0.8 * x_reflected
    assert abs(np.median(result.p[behind]) / s5.p - 1.0) < 0.005
    assert np.max(np.abs(result.u[behind])) < 0.01 * s5.a
    # and the reflected shock sits where the normal-shock relations put it
    front = x[np.argmax(result.p < 0.5 * (s2.p + s5.p))]
    assert abs(front - x_reflected) < 4 * dx
