"""Tests for shockbed.exact: exact Riemann solver and linear filtration solution."""

import math

import numpy as np
import pytest

from shockbed.exact import (
    darcy_filtration,
    filtration_diffusivity,
    riemann_profile,
    sample,
    star_state,
)
from shockbed.gas import GAMMA, GasState, normal_shock, reflected_shock

G = GAMMA

# Toro (2009), Tables 4.1 and 4.2: initial data and (p*, u*) as printed, with a
# tolerance of half a unit in the last printed digit. Test 5's data are themselves
# rounded outputs of tests 3 and 4, so its printed p* is only good to ~1e-5 relative.
TORO = [
    ("1 Sod", (1.0, 0.0, 1.0), (0.125, 0.0, 0.1), 0.30313, 5e-6, 0.92745, 5e-6),
    ("2 123", (1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 0.00189, 5e-6, 0.0, 5e-6),
    ("3 blast", (1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), 460.894, 5e-4, 19.5975, 5e-5),
    ("4 blast", (1.0, 0.0, 0.01), (1.0, 0.0, 100.0), 46.0950, 5e-5, -6.19633, 5e-6),
    (
        "5 collision",
        (5.99924, 19.5975, 460.894),
        (5.99242, -6.19633, 46.0950),
        1691.64,
        1e-2,
        8.68975,
        5e-5,
    ),
]


@pytest.mark.parametrize("name, WL, WR, p_ref, p_tol, u_ref, u_tol", TORO, ids=[t[0] for t in TORO])
def test_toro_star_states(name, WL, WR, p_ref, p_tol, u_ref, u_tol):
    p, u = star_state(WL, WR)
    assert abs(p - p_ref) <= p_tol
    assert abs(u - u_ref) <= u_tol


def entropy(rho, p):
    return p / rho**G


def test_sod_star_densities_and_waves():
    WL, WR = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    p_star, u_star = star_state(WL, WR)
    # Toro Table 4.3: rho*L = 0.42632, rho*R = 0.26557.
    rho, u, p = sample(WL, WR, [u_star - 1e-9, u_star + 1e-9])
    assert abs(rho[0] - 0.42632) <= 5e-6
    assert abs(rho[1] - 0.26557) <= 5e-6
    np.testing.assert_allclose(p, p_star, rtol=1e-14)
    np.testing.assert_allclose(u, u_star, rtol=1e-14)
    # Far field is untouched.
    rho, u, p = sample(WL, WR, [-10.0, 10.0])
    np.testing.assert_array_equal(rho, [1.0, 0.125])
    np.testing.assert_array_equal(u, [0.0, 0.0])
    np.testing.assert_array_equal(p, [1.0, 0.1])


def test_blast_star_densities():
    WL, WR = (1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)
    _, u_star = star_state(WL, WR)
    rho, _, _ = sample(WL, WR, [u_star - 1e-9, u_star + 1e-9])
    # Toro Table 4.3: rho*L = 0.57506, rho*R = 5.99924.
    assert abs(rho[0] - 0.57506) <= 5e-6
    assert abs(rho[1] - 5.99924) <= 5e-6


def test_rarefaction_fan_is_isentropic_and_continuous():
    WL, WR = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    p_star, u_star = star_state(WL, WR)
    aL = math.sqrt(G * 1.0 / 1.0)
    a_starL = aL * (p_star / 1.0) ** ((G - 1) / (2 * G))
    head, tail = -aL, u_star - a_starL
    s = np.linspace(head, tail, 101)
    rho, u, p = sample(WL, WR, s)
    np.testing.assert_allclose(entropy(rho, p), 1.0, rtol=1e-12)
    # Left-running fan: the right-going Riemann invariant is constant.
    a = np.sqrt(G * p / rho)
    np.testing.assert_allclose(u + 2 * a / (G - 1), 2 * aL / (G - 1), rtol=1e-12)
    # Inside the fan the characteristic speed u - a equals x/t.
    np.testing.assert_allclose(u - a, s, atol=1e-12)
    # Continuous at head and tail.
    eps = 1e-10
    r, uu, pp = sample(WL, WR, [head - eps, head + eps, tail - eps, tail + eps])
    np.testing.assert_allclose(r[0], r[1], rtol=1e-8)
    np.testing.assert_allclose(r[2], r[3], rtol=1e-8)
    np.testing.assert_allclose(pp[2], p_star, rtol=1e-8)


def test_sod_shock_satisfies_rankine_hugoniot():
    WL, WR = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    s = np.linspace(0.0, 3.0, 30001)
    rho, u, p = sample(WL, WR, s)
    i = np.flatnonzero(np.diff(p))[-1]  # last jump: the right shock
    S = 0.5 * (s[i] + s[i + 1])
    a, b = (rho[i], u[i] - S, p[i]), (rho[i + 1], u[i + 1] - S, p[i + 1])
    # Located to the grid spacing; fluxes agree to that accuracy.
    mass = (a[0] * a[1], b[0] * b[1])
    mom = (a[0] * a[1] ** 2 + a[2], b[0] * b[1] ** 2 + b[2])
    assert mass[0] == pytest.approx(mass[1], rel=1e-3)
    assert mom[0] == pytest.approx(mom[1], rel=1e-3)


def test_sample_shapes_and_symmetry():
    WL, WR = (1.0, -2.0, 0.4), (1.0, 2.0, 0.4)
    rho, u, p = sample(WL, WR, 0.3)
    assert rho.shape == () and u.shape == () and p.shape == ()
    grid = np.linspace(-3, 3, 24).reshape(4, 6)
    rho, u, p = sample(WL, WR, grid)
    assert rho.shape == grid.shape
    # The 123 problem is mirror symmetric about x = 0.
    s = np.linspace(-3, 3, 61)
    rho, u, p = sample(WL, WR, s)
    np.testing.assert_allclose(rho, rho[::-1], rtol=1e-12)
    np.testing.assert_allclose(u, -u[::-1], atol=1e-12)
    assert p.min() == pytest.approx(0.00189, abs=5e-6)


def test_mirror_problem():
    WL, WR = (1.0, 0.3, 1.0), (0.2, -0.1, 0.15)
    s = np.linspace(-3, 3, 121)
    r1, u1, p1 = sample(WL, WR, s)
    r2, u2, p2 = sample((WR[0], -WR[1], WR[2]), (WL[0], -WL[1], WL[2]), -s)
    np.testing.assert_allclose(r1, r2, rtol=1e-12)
    np.testing.assert_allclose(u1, -u2, atol=1e-12)
    np.testing.assert_allclose(p1, p2, rtol=1e-12)


def test_riemann_profile_matches_sample():
    WL, WR = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    x = np.linspace(0.0, 1.0, 11)
    got = riemann_profile(WL, WR, x, 0.2, x0=0.5)
    ref = sample(WL, WR, (x - 0.5) / 0.2)
    for g, r in zip(got, ref):
        np.testing.assert_array_equal(g, r)
    with pytest.raises(ValueError, match="t"):
        riemann_profile(WL, WR, x, 0.0)


def test_vacuum_and_bad_states_raise():
    with pytest.raises(ValueError, match="vacuum"):
        star_state((1.0, -10.0, 0.4), (1.0, 10.0, 0.4))
    with pytest.raises(ValueError, match="vacuum"):
        sample((1.0, -10.0, 0.4), (1.0, 10.0, 0.4), 0.0)
    with pytest.raises(ValueError, match="left"):
        star_state((0.0, 0.0, 1.0), (1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="right"):
        star_state((1.0, 0.0, 1.0), (1.0, 0.0, -1.0))
    with pytest.raises(ValueError, match="gamma"):
        star_state((1.0, 0.0, 1.0), (1.0, 0.0, 1.0), gamma=1.0)


def W(state: GasState, u: float):
    return (state.rho, u, state.p)


def test_single_left_facing_shock_from_normal_shock():
    # Convention of shockbed: incident shock travels towards -x (towards the wall).
    s1 = GasState(1.0e5, 293.0)
    s2 = normal_shock(1.3, s1.p, s1.T)
    ws = 1.3 * s1.a
    WL, WR = W(s1, 0.0), W(s2, -s2.u)
    p_star, u_star = star_state(WL, WR)
    assert p_star == pytest.approx(s2.p, rel=1e-10)
    assert u_star == pytest.approx(-s2.u, rel=1e-10)
    rho, u, p = sample(WL, WR, [-ws * (1 + 1e-6), -ws * (1 - 1e-6), 0.0, 1e3])
    np.testing.assert_allclose(rho, [s1.rho, s2.rho, s2.rho, s2.rho], rtol=1e-9)
    np.testing.assert_allclose(u, [0.0, -s2.u, -s2.u, -s2.u], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(p, [s1.p, s2.p, s2.p, s2.p], rtol=1e-9)


def test_ms13_shock_tube_state2_vs_state1():
    s1 = GasState(1.0e5, 293.0)
    s2 = normal_shock(1.3, s1.p, s1.T)
    ws = 1.3 * s1.a
    WL, WR = W(s2, s2.u), W(s1, 0.0)
    p_star, u_star = star_state(WL, WR)
    assert p_star == pytest.approx(s2.p, rel=1e-10)
    assert u_star == pytest.approx(s2.u, rel=1e-10)
    rho, u, p = sample(WL, WR, [ws * (1 - 1e-6), ws * (1 + 1e-6)])
    np.testing.assert_allclose(p, [s2.p, s1.p], rtol=1e-9)
    np.testing.assert_allclose(rho, [s2.rho, s1.rho], rtol=1e-9)


def test_symmetric_collision_is_rigid_wall_reflection():
    # State 2 hitting its mirror image is the reflection from a rigid wall at x = 0.
    s2 = normal_shock(1.3, 1.0e5, 293.0)
    s5, speed, _ = reflected_shock(1.3, 1.0e5, 293.0)
    WL, WR = W(s2, s2.u), W(s2, -s2.u)
    p_star, u_star = star_state(WL, WR)
    assert p_star == pytest.approx(s5.p, rel=1e-10)
    assert u_star == pytest.approx(0.0, abs=1e-9)
    rho, u, p = sample(WL, WR, [speed * (1 - 1e-6), speed * (1 + 1e-6)])
    np.testing.assert_allclose(rho, [s5.rho, s2.rho], rtol=1e-9)
    np.testing.assert_allclose(p, [s5.p, s2.p], rtol=1e-9)


# --- linear filtration ------------------------------------------------------------


def test_filtration_diffusivity():
    # N2 at about 2 bar (physics notes: ~120 m2/s).
    D = filtration_diffusivity(0.00496e-6, 2.0e5, 0.46, 1.8e-5)
    assert D == pytest.approx(0.00496e-6 * 2.0e5 / (0.46 * 1.8e-5), rel=1e-14)
    assert 115 < D < 125
    for bad in ({"f_m2": 0.0}, {"p0": -1.0}, {"mu": 0.0}, {"eps": 0.0}, {"eps": 1.5}):
        args = {"f_m2": 1e-9, "p0": 1e5, "eps": 0.4, "mu": 1.8e-5, **bad}
        with pytest.raises(ValueError, match=next(iter(bad))):
            filtration_diffusivity(**args)


def test_darcy_boundary_initial_and_far_field():
    p0, dp, D = 1.0e5, 2.0e3, 100.0
    assert darcy_filtration(0.0, 1e-3, p0, dp, D) == p0 + dp
    assert darcy_filtration(0.0, 0.0, p0, dp, D) == p0 + dp
    assert darcy_filtration(0.05, 0.0, p0, dp, D) == p0
    assert darcy_filtration(100.0, 1e-3, p0, dp, D) == pytest.approx(p0, rel=1e-15)
    # At the similarity point x = 2 sqrt(D t) the overpressure is erfc(1) dp.
    t = 1e-3
    x = 2 * math.sqrt(D * t)
    assert darcy_filtration(x, t, p0, dp, D) == pytest.approx(p0 + dp * math.erfc(1.0), rel=1e-14)
    out = darcy_filtration(np.linspace(0, 1, 7), t, p0, dp, D)
    assert out.shape == (7,) and np.all(np.diff(out) < 0)
    with pytest.raises(ValueError, match="D"):
        darcy_filtration(0.1, t, p0, dp, 0.0)
    with pytest.raises(ValueError):
        darcy_filtration(-0.1, t, p0, dp, D)


def test_darcy_solves_diffusion_equation():
    p0, dp, D = 1.0e5, 2.0e3, 28.0
    x, t, h, k = 0.05, 2e-4, 1e-4, 1e-8
    dpdt = (darcy_filtration(x, t + k, p0, dp, D) - darcy_filtration(x, t - k, p0, dp, D)) / (2 * k)
    d2pdx2 = (
        darcy_filtration(x + h, t, p0, dp, D)
        - 2 * darcy_filtration(x, t, p0, dp, D)
        + darcy_filtration(x - h, t, p0, dp, D)
    ) / h**2
    assert dpdt == pytest.approx(D * d2pdx2, rel=1e-4)


def test_darcy_mass_inflow():
    # Excess gas in the layer: integral of (p - p0) dx = dp * 2 sqrt(D t / pi).
    p0, dp, D, t = 1.0e5, 2.0e3, 5.0, 3e-3
    x = np.linspace(0.0, 20 * math.sqrt(D * t), 20001)
    trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2 has only trapz
    excess = trapezoid(darcy_filtration(x, t, p0, dp, D) - p0, x)
    assert excess == pytest.approx(dp * 2 * math.sqrt(D * t / math.pi), rel=1e-6)
