"""Sub-cycled grains: the order and Biot tests of tests/test_deformable.py at 1600 m/s.

Above the gas's signal speed the skeleton's sets the step: the loop sub-cycles the
grains inside each gas step with the gas pressure frozen (numerics.skeleton). These
are the linear skeleton wave (speed and observed order) and Biot's fast and slow
standing modes (phase speed and damping against the 4x4 linear dispersion) with a
skeleton of 1600 m/s, each run asserting that it was sub-cycled.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import PHI_MAX, Skeleton, run
from shockbed.numerics import skeleton as sk
from shockbed.scene import Model

from helpers.grids import centres
from test_deformable import (CP_S, P0, RHO0, RHO_P, T0, _skeleton_wave,
                             _standing_mode_matrix)

C_S = 1600.0


def test_subcycled_linear_skeleton_wave_speed_and_observed_order():
    errors = []
    for cells in (500, 1000, 2000):
        x, res, exact, c, _, base = _skeleton_wave(cells, t_end=0.15e-3, c_s=C_S)
        assert res.substeps >= 4 * res.steps          # sub-cycled: 1600 m/s over the gas's ~350
        dphi = res.phi - base
        errors.append(np.mean(np.abs(dphi - exact)) / np.mean(exact))
        if cells == 2000:
            speed = (np.sum(x * dphi) / np.sum(dphi) - 0.15) / 0.15e-3
            assert speed == pytest.approx(C_S, rel=1e-2)
            assert speed == pytest.approx(c, rel=1e-3)
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 2e-3, errors
    assert np.all(order > 1.8), (errors, order)


def _biot_rates(mode, c_s=C_S):
    """Measured and predicted (phase speed, damping rate) of one standing mode."""
    length, n = 0.1, 800
    dx, x = centres(n, length)
    k = 2 * np.pi / length
    phi0 = 0.54
    base = phi0 + 2e-4
    c_b = sk.skeleton_speed(base, phi0, PHI_MAX, c_s)
    d = 0.45e-3
    mu = float(gas.viscosity(T0))
    K = 180.0 * mu * base ** 2 / ((1 - base) * d * d)
    lam, vec = np.linalg.eig(_standing_mode_matrix(k, base, c_b, K))
    pick = np.argsort(-np.abs(lam.imag))
    # at 1600 m/s the skeleton-like wave is the faster one
    j = pick[2] if mode == "gas" else pick[0]
    assert abs(lam[j].imag) > abs(lam[j].real)
    X = 10.0 * np.real(vec[:, j] / vec[0, j])
    dphi = X[3] * np.cos(k * x)
    assert np.all(np.abs(X[3]) < 1e-4)
    skel = Skeleton(n, base + dphi, d, RHO_P, CP_S, c_s, phi0=phi0)
    p = P0 + X[0] * np.cos(k * x)
    rho = RHO0 * (p / P0) ** (1 / gas.GAMMA)
    period = 2 * np.pi / abs(lam[j].imag)
    t_end = min(3 * period, 2.0 / abs(lam[j].real))
    times = np.linspace(0, t_end, 31)
    zs, sub = [], []
    left = np.linalg.inv(vec)[j]
    for t in times[1:]:
        res = run(rho, X[1] * np.sin(k * x), p, dx, t, skeleton=skel,
                  solid_v=X[2] * np.sin(k * x), solid_T=T0, bc_right="wall",
                  model=Model(drag="darcy", heat_exchange="none"))
        sub.append(res.substeps / res.steps)
        proj = np.array([np.sum((res.p - P0) * np.cos(k * x)), np.sum(res.u * np.sin(k * x)),
                         np.sum(res.v * np.sin(k * x)),
                         np.sum((res.phi - base) * np.cos(k * x))]) * 2 / n
        zs.append(left @ proj)
    zs = np.array(zs)
    rate_imag = np.polyfit(times[1:], np.unwrap(np.angle(zs)), 1)[0]
    rate_real = np.polyfit(times[1:], np.log(np.abs(zs)), 1)[0]
    return (abs(rate_imag) / k, rate_real), (abs(lam[j].imag) / k, lam[j].real), min(sub)


@pytest.mark.parametrize("mode", ["gas", "skeleton"])
def test_subcycled_biot_waves_with_drag(mode):
    (speed, damping), (speed_biot, damping_biot), sub = _biot_rates(mode)
    assert sub >= 4.0                                  # every run sub-cycled
    assert speed == pytest.approx(speed_biot, rel=2e-2)
    assert damping == pytest.approx(damping_biot, rel=2e-2)
