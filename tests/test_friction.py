"""Side-wall friction of the deformable skeleton (Janssen): rest, sliding, conservation.

The wall shear per volume is mu_w K sigma P/A with P/A = 4 / width; at rest it
is static Coulomb friction (an implicit projection in
``shockbed.numerics.grains.grain_update``), so a bed the friction holds keeps
every bit of its state.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import (PHI_MAX, Skeleton, friction_rate, hydrostatic_packing,
                                        initial_conserved, janssen_packing, run)
from shockbed.numerics import skeleton as sk
from shockbed.scene import Model, Scene

from helpers.ode import rk4_march

P0, T0 = 1.0e5, 293.0
RHO0 = P0 / (gas.R_AIR * T0)
RHO_P, CP_S, D = 7410.0, 449.0, 0.45e-3      # N4's grains (iron)
PHI0, C_S, G = 0.60, 200.0, 9.81
FRICTION = Model(wall_friction=0.3, janssen_k=0.5)
WIDTH = 0.031


def test_friction_rate_is_mu_k_perimeter_over_area():
    assert friction_rate(FRICTION, WIDTH) == pytest.approx(0.3 * 0.5 * 4.0 / 0.031, rel=1e-15)
    assert friction_rate(Model(), WIDTH) == 0.0
    with pytest.raises(ValueError, match="model.wall_friction"):
        Model(wall_friction=-0.1)
    with pytest.raises(ValueError, match="model.janssen_k"):
        Model(janssen_k=0.0)
    with pytest.raises(ValueError, match="geometry.tube_width_mm"):
        Scene().with_overrides({"geometry.tube_width_mm": 0.0})


def _column(phi, dx, model=FRICTION, t_end=3e-3, n_gas=40):
    """A bed of packing ``phi`` on the end-wall under gravity in still gas, closed far end."""
    ns = len(phi)
    n = ns + n_gas
    skel = Skeleton(ns, phi, D, RHO_P, CP_S, C_S, phi0=PHI0)
    return run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), dx, t_end, skeleton=skel,
               model=model, solid_T=T0, gravity=G, bc_right="wall", tube_width=WIDTH)


def _continuous_janssen(depth, fric, h_max=2e-5):
    """sigma(z) of dsigma/dz = rho_p phi(sigma) g - fric sigma, sigma(0) = 0 (z below the top).

    Classical RK4 (:func:`helpers.ode.rk4_march`) in steps of at most ``h_max``
    (error ~ (h fric)^4, 1e-15 relative).
    """
    span = PHI_MAX - PHI0
    modulus = RHO_P * C_S ** 2
    rhs = lambda s: RHO_P * (PHI0 + s * span / (modulus * span + s)) * G - fric * s
    return rk4_march(rhs, 0.0, depth, h_max)


def _janssen_state(cells_per_mm, length=0.138, slack=1e-6):
    dx = 1e-3 / cells_per_mm
    ns = int(round(length / dx))
    fric = friction_rate(FRICTION, WIDTH)
    phi = janssen_packing(ns, PHI0, RHO_P, C_S, G, dx, fric, mobilisation=1.0 - slack)
    return phi, dx, fric


def test_janssen_state_is_held_exactly_and_converges_to_janssen():
    phi, dx, fric = _janssen_state(2.0)
    ns = phi.size
    res = _column(phi, dx)
    assert res.steps > 2000
    # the scheme's own equilibrium: every bit of the packing kept, no grain leaves; the
    # grains' velocity is the last half step's drag of the gas's round-off motion (u ~ 1e-13)
    assert np.max(np.abs(res.v)) < 1e-15 and np.array_equal(res.phi[:ns], phi)
    assert np.all(res.phi[ns:] == 0.0)
    assert np.max(np.abs(res.u)) < 1e-10 and np.max(np.abs(res.p / P0 - 1.0)) < 1e-13
    # the walls carry the weight the end-wall does not: exp(-L / lambda) of it reaches it
    sigma = np.array([sk.stress(f, PHI0, PHI_MAX, RHO_P * C_S ** 2) for f in phi])
    weight = RHO_P * G * dx * phi.sum()
    lam = 1.0 / fric
    janssen = weight * lam / (ns * dx) * (1 - np.exp(-ns * dx / lam))   # rho_c g lambda (...)
    assert sigma[0] == pytest.approx(janssen, rel=2e-2) and janssen < 0.4 * weight
    # the end-wall's impulse is the stress at the wall, the friction's the rest of the weight
    left, right, grid, grav = res.impulse
    assert res.extra["friction_impulse"] > 0.0
    fr = res.extra["friction_impulse"]
    assert abs(left - right + fr + grav) < 1e-9 * abs(grav)      # nothing moves
    # the end-wall (its gas pressure aside) carries the stress at the wall face, W_0 + D_0
    wall_face = sigma[0] + 0.5 * RHO_P * G * dx * phi[0]
    assert (left - right) / (-grav) == pytest.approx(wall_face / weight, rel=1e-6)
    assert abs(res.extra["friction_heat"]) < 1e-15        # the drag round-off's kinetic energy
    assert res.extra["compaction_heat_negative"] == 0


def test_janssen_state_approaches_the_continuous_profile_at_first_order():
    errors = []
    for cpm in (1.0, 2.0, 4.0):
        phi, dx, fric = _janssen_state(cpm)
        ns = phi.size
        sigma = np.array([sk.stress(f, PHI0, PHI_MAX, RHO_P * C_S ** 2) for f in phi])
        depth = (ns - np.arange(ns) - 0.5) * dx
        exact = _continuous_janssen(depth, fric)
        errors.append(np.max(np.abs(sigma - exact)) / exact.max())
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("janssen max errors", errors, "orders", order)
    assert errors[-1] < 1e-2
    assert np.all(order > 0.9)


def test_the_slack_below_full_mobilisation_changes_the_profile_by_its_size():
    # at full mobilisation the stick test compares equal numbers and round-off decides: the
    # packing holds sigma to ~1e-11 (phi - phi0 ~ 1e-5 stored to 1e-16), so the forces
    # D_{i+1} - D_i ~ 1 % of sigma to ~1e-9; the held state is built 1e-6 below the bound
    a, dx, fric = _janssen_state(2.0, slack=1e-6)
    b, _, _ = _janssen_state(2.0, slack=0.0)
    modulus = RHO_P * C_S ** 2
    sa = np.array([sk.stress(f, PHI0, PHI_MAX, modulus) for f in a])
    sb = np.array([sk.stress(f, PHI0, PHI_MAX, modulus) for f in b])
    assert np.max(np.abs(sa / sb - 1.0)) < 2e-6


def test_zero_friction_janssen_is_the_hydrostatic_state():
    dx = 0.5e-3
    a = janssen_packing(200, PHI0, RHO_P, C_S, G, dx, 0.0)
    b = hydrostatic_packing(200, PHI0, RHO_P, C_S, G, dx)
    assert np.max(np.abs(a - b)) < 1e-15


def test_hydrostatic_bed_with_friction_stays_exactly_at_rest():
    dx = 0.5e-3
    phi = hydrostatic_packing(276, PHI0, RHO_P, C_S, G, dx)
    res = _column(phi, dx, t_end=2e-3)
    assert np.max(np.abs(res.v)) < 1e-15 and np.array_equal(res.phi[:276], phi)
    # no friction is needed: the end-wall carries the whole weight
    assert abs(res.extra["friction_impulse"]) < 1e-9 * abs(res.impulse[3])


PLUG_PHI0 = 0.54


def _plug(v0, t_end, model=FRICTION, phi1=0.56, n=400, dx=0.5e-3):
    """A compressed bed filling a closed box, sliding at v0 in gas at 1 Pa, no drag, no g."""
    p = 1.0
    skel = Skeleton(n, phi1, D, RHO_P, CP_S, C_S, phi0=PLUG_PHI0)
    rho = np.full(n, p / (gas.R_AIR * T0))
    mdl = Model(drag="none", heat_exchange="none", wall_friction=model.wall_friction,
                janssen_k=model.janssen_k)
    q = initial_conserved(rho, 0.0, np.full(n, p), skel, v0, T0)
    res = run(rho, np.zeros(n), np.full(n, p), dx, t_end, skeleton=skel, solid_v=v0,
              solid_T=T0, model=mdl, bc_right="wall", tube_width=WIDTH)
    return res, q, skel


def test_sliding_plug_decelerates_at_mu_k_sigma_p_over_a_then_sticks():
    phi1, v0 = 0.56, 1.0
    sigma = sk.stress(phi1, PLUG_PHI0, PHI_MAX, RHO_P * C_S ** 2)
    decel = friction_rate(FRICTION, WIDTH) * sigma / (RHO_P * phi1)
    t_stop = v0 / decel                     # 18 us; the walls' waves need 0.4 ms to the middle
    for t_end in (0.5 * t_stop, 2.0 * t_stop):
        res, _, _ = _plug(v0, t_end, phi1=phi1)
        mid = res.v[180:220]
        expected = max(v0 - decel * t_end, 0.0)
        assert np.all(np.abs(mid - expected) < 1e-12 * v0), (t_end, mid[:3], expected)
        assert np.all(res.phi[180:220] == res.phi[200])
    assert np.all(mid == 0.0)               # stuck: exactly at rest


def test_sliding_plug_conserves_momentum_and_energy_with_the_friction_counted():
    v0 = 1.0
    res, q, skel = _plug(v0, 0.3e-3)
    e = res.conserved
    dx = 0.5e-3
    left, right, grid, grav = res.impulse
    change = (e[1].sum() + e[4].sum() - q[1].sum() - q[4].sum()) * dx
    fr = res.extra["friction_impulse"]
    # the friction stops the plug's inside (the end-walls' waves stop its ends): the plug
    # had 830 N s/m2; the walls push with the plug's stress on both sides, 2.2e3 N s/m2
    assert -0.5 * RHO_P * 0.56 * v0 * 400 * dx < fr < -0.3 * RHO_P * 0.56 * v0 * 400 * dx
    assert np.all(res.v[20:380] == 0.0)
    assert abs(change - (left - right + fr)) < 1e-13 * abs(left)
    total0 = (q[2].sum() + q[5].sum()) * dx
    total1 = (e[2].sum() + e[5].sum()) * dx
    assert abs(total1 / total0 - 1.0) < 1e-14
    # the friction heat is the grains' kinetic energy it removed
    kinetic = 0.5 * RHO_P * 0.56 * v0 ** 2 * 400 * dx
    assert 0.9 * kinetic < res.extra["friction_heat"] < 1.02 * kinetic
    assert (e[5].sum() - q[5].sum()) * dx >= res.extra["friction_heat"] * (1 - 1e-9)


def test_closed_box_with_friction_drag_and_heat_conserves_to_round_off():
    n, dx = 120, 1e-3
    x = (np.arange(n) + 0.5) / n
    p = P0 * (1.0 + 0.8 * np.exp(-((x - 0.3) / 0.05) ** 2))
    rho = p / (gas.R_AIR * T0)
    phi = 0.54 + 0.004 * np.exp(-((x - 0.7) / 0.08) ** 2)
    skel = Skeleton(n, phi, 0.45e-3, 7410.0, 449.0, 300.0, phi0=0.54)
    v0 = 0.5 * np.sin(6.0 * x)
    mdl = Model(drag="ergun", heat_exchange="colburn", nusselt_floor="2", wall_friction=0.3)
    q = initial_conserved(rho, 0.0, p, skel, v0, T0 + 20.0 * x)
    res = run(rho, np.zeros(n), p, dx, 3e-3, skeleton=skel, solid_v=v0, solid_T=T0 + 20.0 * x,
              bc_right="wall", model=mdl, tube_width=WIDTH)
    e = res.conserved
    assert abs(e[0].sum() / q[0].sum() - 1) < 1e-14 and abs(e[3].sum() / q[3].sum() - 1) < 1e-14
    left, right, grid, grav = res.impulse
    fr = res.extra["friction_impulse"]
    change = (e[1].sum() + e[4].sum() - q[1].sum() - q[4].sum()) * dx
    assert abs(fr) > 1e-3 * abs(left)
    assert abs(change - (left - right + fr)) < 1e-13 * abs(left)
    assert abs((e[2].sum() + e[5].sum()) / (q[2].sum() + q[5].sum()) - 1) < 1e-14
    assert res.extra["friction_heat"] > 0.0
