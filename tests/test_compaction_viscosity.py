"""The compaction viscosity of the deformable skeleton: a steady viscous compaction front.

tau = (mu_c phi / eps) v_x on the grains (Baer & Nunziato's compaction relaxation with
incompressible grains), integrated implicitly
(``shockbed.numerics.compaction_viscosity.viscous_step``).
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import PHI_MAX, Skeleton, initial_conserved, run
from shockbed.numerics import skeleton as sk
from shockbed.scene import Model

from helpers.ode import rk4_march

T0 = 293.0
RHO_P, CP_S, D = 960.0, 775.0, 1.67e-3     # N2's grains
PHI0, C_S, SPEED = 0.54, 200.0, 10.0
MODULUS = RHO_P * C_S ** 2


def _rankine_hugoniot():
    lo, hi = PHI0 + 1e-12, PHI_MAX - 1e-12
    f = lambda ph: sk.stress(ph, PHI0, PHI_MAX, MODULUS) * (ph - PHI0) \
        - RHO_P * PHI0 * ph * SPEED ** 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    phi1 = 0.5 * (lo + hi)
    return phi1, PHI0 * SPEED / (phi1 - PHI0)


def _front_ode(mu_c, xi):
    """phi(xi) of the steady front, phi((phi0 + phi1) / 2) at xi = 0 (RK4 from the middle).

    In the front's frame the mass flux is phi (v - U) = -J, J = phi0 (V + U), and the
    momentum rho_p phi v (v - U) + sigma - tau is the state ahead's, so
    dphi/dxi = eps phi / (mu_c J) [sigma(phi) - rho_p J^2 (1/phi0 - 1/phi)].
    """
    phi1, front = _rankine_hugoniot()
    j = PHI0 * (SPEED + front)
    rhs = lambda ph: (1 - ph) * ph / (mu_c * j) * (
        sk.stress(ph, PHI0, PHI_MAX, MODULUS) - RHO_P * j * j * (1 / PHI0 - 1 / ph))
    return rk4_march(rhs, 0.5 * (PHI0 + phi1), xi, 2e-6)


def _piston(mu_c, n, t_end=0.5e-3, length=0.2, **kw):
    dx = length / n
    p = 1.0
    skel = Skeleton(n, PHI0, D, RHO_P, CP_S, C_S)
    model = Model(drag="none", heat_exchange="none", compaction_viscosity=mu_c)
    rho = np.full(n, p / (gas.R_AIR * T0))
    q = initial_conserved(rho, 0.0, np.full(n, p), skel, -SPEED, T0)
    res = run(rho, np.zeros(n), np.full(n, p), dx, t_end, skeleton=skel, solid_v=-SPEED,
              solid_T=T0, model=model, bc_right="transmissive", **kw)
    return res, q, dx


def _front_error(mu_c, n, t_end=1.2e-3, length=0.4):
    res, _, dx = _piston(mu_c, n, t_end=t_end, length=length)
    phi1, _ = _rankine_hugoniot()
    x = (np.arange(n) + 0.5) * dx
    mid = 0.5 * (PHI0 + phi1)
    k = np.nonzero(res.phi < mid)[0][0]           # first cell past the middle
    x_mid = x[k - 1] + (mid - res.phi[k - 1]) / (res.phi[k] - res.phi[k - 1]) * dx
    span = phi1 - PHI0
    inside = (res.phi > PHI0 + 0.02 * span) & (res.phi < phi1 - 0.02 * span)
    exact = _front_ode(mu_c, x[inside] - x_mid)
    return np.max(np.abs(res.phi[inside] - exact)) / span, inside.sum(), res


def test_viscous_front_follows_its_ode():
    # mu_c = 100 Pa s: the front is 25 mm wide (100 cells at 4 cells/mm) after 270 mm of run;
    # what is left is the start's transient, not the grid (it halves the width in cells)
    mu_c = 100.0
    e1, cells1, _ = _front_error(mu_c, 1600)
    e2, cells2, res = _front_error(mu_c, 3200)
    print("viscous front: max error / (phi1 - phi0)", e1, e2, "cells in it", cells1, cells2)
    assert cells1 > 80 and cells2 > 160                # the front is resolved
    assert e1 < 2e-3 and e2 < 2e-3
    # the viscous heat is >= 0 cell by cell by construction; the scheme's own residual H_c
    # still goes negative in cells (docs/deformable.md, the compaction heat): not asserted
    assert res.extra["viscous_heat"] > 0.0


def test_the_front_approaches_its_steady_structure_in_time():
    early, _, _ = _front_error(200.0, 1600, t_end=0.5e-3)
    late, _, _ = _front_error(200.0, 1600, t_end=1.2e-3)
    assert late < 0.3 * early and late < 1.5e-2


def test_without_viscosity_the_same_front_is_a_few_cells_wide():
    res, _, dx = _piston(0.0, 800)
    phi1, _ = _rankine_hugoniot()
    span = phi1 - PHI0
    inside = (res.phi > PHI0 + 0.02 * span) & (res.phi < phi1 - 0.02 * span)
    assert inside.sum() < 10 and res.extra["viscous_heat"] == 0.0


def test_the_end_wall_stress_t5_carries_the_viscous_push():
    # the wall's impulse includes the viscous stress's push: T5 (sampled) must too
    res, _, dx = _piston(2.0e3, 800, t_end=0.3e-3, sample_dt=1e-6)
    t, t5 = res.sample_times, res.wall[0]
    integral = np.sum(0.5 * (t5[1:] + t5[:-1]) * np.diff(t)) + t5[0] * t[0]
    sigma_only = res.wall[1]
    assert integral == pytest.approx(res.impulse[0], rel=1e-2)
    assert np.sum(0.5 * (sigma_only[1:] + sigma_only[:-1]) * np.diff(t)) < 0.9 * res.impulse[0]


def test_closed_box_with_viscosity_and_friction_conserves_to_round_off():
    n, dx = 120, 1e-3
    x = (np.arange(n) + 0.5) / n
    p0 = 1.0e5
    p = p0 * (1.0 + 0.8 * np.exp(-((x - 0.3) / 0.05) ** 2))
    rho = p / (gas.R_AIR * T0)
    phi = 0.54 + 0.004 * np.exp(-((x - 0.7) / 0.08) ** 2)
    skel = Skeleton(n, phi, 0.45e-3, 7410.0, 449.0, 300.0, phi0=0.54)
    v0 = 0.5 * np.sin(6.0 * x)
    model = Model(drag="ergun", heat_exchange="colburn", nusselt_floor="2", wall_friction=0.3,
                  compaction_viscosity=1.0e4)
    q = initial_conserved(rho, 0.0, p, skel, v0, T0 + 20.0 * x)
    res = run(rho, np.zeros(n), p, dx, 3e-3, skeleton=skel, solid_v=v0, solid_T=T0 + 20.0 * x,
              bc_right="wall", model=model)
    e = res.conserved
    assert abs(e[0].sum() / q[0].sum() - 1) < 1e-14 and abs(e[3].sum() / q[3].sum() - 1) < 1e-14
    left, right, grid, grav = res.impulse
    fr = res.extra["friction_impulse"]
    change = (e[1].sum() + e[4].sum() - q[1].sum() - q[4].sum()) * dx
    assert abs(change - (left - right + fr)) < 1e-13 * abs(left)
    assert abs((e[2].sum() + e[5].sum()) / (q[2].sum() + q[5].sum()) - 1) < 1e-14
    assert res.extra["viscous_heat"] > 0.0
