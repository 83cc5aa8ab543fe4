"""The plastic skeleton law (issue 18, ``model.skeleton_law = plastic``).

The law (shockbed.numerics.grains.law_*): continuity, zero stress at phi_z,
the energy's derivative, the inverse, the plastic heat, the elastic law
unchanged; then the loop against analytic targets: the loading branch's
Rankine-Hugoniot jump (a piston) with the loop's area as extra heat, the
unloading wave's speed sqrt(M_u / rho_p), the permanent compaction phi_z a
load-unload cycle leaves, and round-off energy with H_p >= 0.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import PHI_MAX, Skeleton, initial_conserved, run
from shockbed.numerics import skeleton as sk
from shockbed.scene import DEFAULT_UNLOADING_RATIO, Model, Numerics, Scene

from test_deformable import _rankine_hugoniot as elastic_jump

T0 = 293.0
RHO_P, CP_S, D = 960.0, 775.0, 1.67e-3     # N2's grains
PHI0, C_S = 0.54, 200.0
M0 = RHO_P * C_S ** 2
R = DEFAULT_UNLOADING_RATIO
PLASTIC = Model(drag="none", heat_exchange="none", skeleton_law="plastic")
ELASTIC = Model(drag="none", heat_exchange="none")
#: the loop's tests run with both grain fluxes (numerics.grain_flux)
GRAIN_FLUXES = pytest.mark.parametrize("grain_flux", ["lax_friedrichs", "continuous"])


def _law(phi, pm, ratio=R):
    return sk.law_stress(phi, pm, PHI0, PHI_MAX, M0, ratio)


def _energy(phi, pm, ratio=R):
    return sk.law_energy(phi, pm, PHI0, PHI_MAX, M0, ratio)


def _phi_z(pm, ratio=R):
    """The zero-stress packing of the unloading branch of pm: the permanent compaction."""
    return pm - sk.stress(pm, PHI0, PHI_MAX, M0) / (ratio * sk.stress_slope(pm, PHI0, PHI_MAX, M0))


# -- the law ------------------------------------------------------------------------------

def test_scene_fields_are_validated_with_the_allowed_values():
    assert Model().skeleton_law == "elastic" and Model().skeleton_unloading_ratio == 5.0
    with pytest.raises(ValueError, match=r"model.skeleton_law = 'hertz'.*\['elastic', "
                                         r"'plastic'\]"):
        Model(skeleton_law="hertz")
    with pytest.raises(ValueError, match=r"model.skeleton_unloading_ratio = 0.5 is out of "
                                         r"range; allowed \[1.0, 1000.0\]"):
        Model(skeleton_unloading_ratio=0.5)
    scene = Scene().with_overrides({"model.skeleton_law": "plastic",
                                    "model.skeleton_unloading_ratio": 3.0})
    assert scene.model.skeleton_law == "plastic" and scene.model.skeleton_unloading_ratio == 3.0


@pytest.mark.parametrize("pm", [0.545, 0.56, 0.6, 0.63])
def test_stress_is_continuous_at_phi_m_and_vanishes_at_phi_z(pm):
    top = sk.stress(pm, PHI0, PHI_MAX, M0)
    assert _law(pm, pm) == top
    h = 1e-9
    mu = R * sk.stress_slope(pm, PHI0, PHI_MAX, M0)
    # below pm the unloading line (no jump at pm), above it the loading law
    assert _law(pm - h, pm) == pytest.approx(top - mu * h, rel=1e-12)
    assert _law(pm - 1e-15, pm) == pytest.approx(top, rel=1e-10)
    assert _law(pm + h, pm) == sk.stress(pm + h, PHI0, PHI_MAX, M0)
    z = _phi_z(pm)
    assert PHI0 < z < pm
    assert _law(z, pm) == pytest.approx(0.0, abs=1e-9 * top)
    assert _law(z - 1e-6, pm) == 0.0 and _law(z + 1e-6, pm) > 0.0
    # unloading slope M_u = r sigma_L'(pm), and the speed sqrt(M_u / rho_p)
    mid = 0.5 * (z + pm)
    assert sk.law_slope(mid, pm, PHI0, PHI_MAX, M0, R) == mu
    assert sk.law_speed(mid, pm, PHI0, PHI_MAX, M0, C_S, R) == pytest.approx(
        np.sqrt(mu / RHO_P), rel=1e-12)
    assert sk.law_speed(z - 1e-6, pm, PHI0, PHI_MAX, M0, C_S, R) == 0.0
    assert sk.law_signal_speed(mid, pm, PHI0, PHI_MAX, C_S, R) >= np.sqrt(mu / RHO_P)


@pytest.mark.parametrize("pm", [0.545, 0.56, 0.6, 0.63])
def test_energy_derivative_is_sigma_over_phi_squared_on_the_unloading_branch(pm):
    # e = E / phi (J per m3 of grains / rho_p): de/dphi = sigma / phi^2 on a branch
    z = _phi_z(pm)
    assert _energy(z, pm) == 0.0 and _energy(z - 1e-4, pm) == 0.0
    for phi in np.linspace(z, pm, 7)[1:]:
        h = 1e-7 * (pm - z)
        lo, hi = max(phi - h, z), phi + h if phi + h <= pm else pm
        de = (_energy(hi, pm) / hi - _energy(lo, pm) / lo) / (hi - lo)
        mid = 0.5 * (lo + hi)
        assert de == pytest.approx(_law(mid, pm) / mid ** 2, rel=1e-5, abs=1e-9 * M0)
    # the closed form against a quadrature of phi int_{phi_z}^{phi} sigma_U / phi'^2
    x = np.linspace(z, pm, 200001)
    y = np.array([_law(f, pm) for f in x]) / x ** 2
    assert pm * np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)) == pytest.approx(_energy(pm, pm),
                                                                              rel=1e-8)
    # the series branch near phi_z and the log branch agree where they meet (y = 0.02)
    cut = z * 1.02
    assert _energy(cut * (1 - 1e-12), pm) == pytest.approx(_energy(cut * (1 + 1e-12), pm),
                                                           rel=1e-9)


def test_inverse_round_trip_on_both_branches():
    for pm in (0.545, 0.56, 0.6):
        z = _phi_z(pm)
        for phi in list(np.linspace(z, pm, 9)[1:]) + [pm + 0.001, pm + 0.02]:
            s = _law(phi, pm)
            assert sk.law_inverse(s, pm, PHI0, PHI_MAX, M0, R) == pytest.approx(phi, abs=1e-14)
        assert sk.law_inverse(0.0, pm, PHI0, PHI_MAX, M0, R) == pytest.approx(z, abs=1e-15)
    # never loaded: loose below phi0, as the elastic inverse
    assert sk.law_inverse(0.0, PHI0, PHI0, PHI_MAX, M0, R) == PHI0


def test_elastic_law_is_todays_law():
    rng = np.random.default_rng(3)
    for phi, pm in zip(rng.uniform(0.5, 0.639, 200), rng.uniform(0.0, 0.639, 200)):
        assert sk.law_stress(phi, pm, PHI0, PHI_MAX, M0, 0.0) == sk.stress(phi, PHI0, PHI_MAX, M0)
        assert sk.law_slope(phi, pm, PHI0, PHI_MAX, M0, 0.0) == sk.stress_slope(phi, PHI0,
                                                                                PHI_MAX, M0)
        assert sk.law_energy(phi, pm, PHI0, PHI_MAX, M0, 0.0) == sk.elastic_energy(
            phi, PHI0, PHI_MAX, M0)
        assert sk.law_speed(phi, pm, PHI0, PHI_MAX, M0, C_S, 0.0) == sk.skeleton_speed(
            phi, PHI0, PHI_MAX, C_S)
        assert sk.law_signal_speed(phi, pm, PHI0, PHI_MAX, C_S, 0.0) == sk.signal_speed(
            phi, PHI0, PHI_MAX, C_S)
        assert sk.law_compression_speed(phi, pm, PHI0, PHI_MAX, C_S, 0.0) == sk.signal_speed(
            phi, PHI0, PHI_MAX, C_S)
        s = sk.stress(phi, PHI0, PHI_MAX, M0)
        assert sk.law_inverse(s, pm, PHI0, PHI_MAX, M0, 0.0) == sk.stress_inverse(
            s, PHI0, PHI_MAX, M0)
        assert sk.plastic_heat(phi, pm, PHI0, PHI_MAX, M0, 0.0) == 0.0


def test_plastic_heat_is_nonnegative_and_telescopes_to_the_loop_area():
    path = np.linspace(PHI0, 0.63, 400)
    steps = [sk.plastic_heat(b, a, PHI0, PHI_MAX, M0, R) for a, b in zip(path[:-1], path[1:])]
    assert min(steps) >= 0.0
    # the loading work E_L minus what the unloading branch gives back: the loop's area
    area = sk.elastic_energy(path[-1], PHI0, PHI_MAX, M0) - _energy(path[-1], path[-1])
    assert area > 0.0
    assert sum(steps) == pytest.approx(area, rel=1e-10)
    # no heat while unloading or reloading below phi_m
    assert sk.plastic_heat(0.55, 0.56, PHI0, PHI_MAX, M0, R) == 0.0


# -- the loop: loading shock, unloading wave, cycle, energy ---------------------------------

def _rankine_hugoniot(speed):
    """Packing and front speed of the compaction shock of the loading law (the elastic one)."""
    return elastic_jump(PHI0, speed, C_S, RHO_P)


def _bed(n, phi, pm=None, v=0.0, model=PLASTIC, t_end=0.5e-3, length=0.2, cells=None,
         bc_right="transmissive", grain_flux="lax_friedrichs"):
    """Grains (in gas at 1 Pa, no drag) on an n-cell grid of ``length``; the end-wall at x = 0."""
    dx = length / n
    p_gas = 1.0
    ns = n if cells is None else cells
    skel = Skeleton(ns, phi, D, RHO_P, CP_S, C_S, phi0=PHI0)
    rho = np.full(n, p_gas / (gas.R_AIR * T0))
    q = initial_conserved(rho, 0.0, np.full(n, p_gas), skel, v, T0,
                          unloading=R if model.skeleton_law == "plastic" else 0.0,
                          max_packing=pm)
    res = run(rho, np.zeros(n), np.full(n, p_gas), dx, t_end, skeleton=skel, solid_v=v,
              solid_T=T0, solid_max_packing=pm, model=model, bc_right=bc_right,
              numerics=Numerics(grain_flux=grain_flux))
    return res, q, dx


@GRAIN_FLUXES
@pytest.mark.parametrize("speed", [2.0, 10.0])
def test_piston_drives_the_loading_branchs_rankine_hugoniot_jump_and_heats_by_the_loop(speed,
                                                                                       grain_flux):
    n, t_end = 800, 0.5e-3
    phi1, front = _rankine_hugoniot(speed)
    runs = {}
    for name, model in (("elastic", ELASTIC), ("plastic", PLASTIC)):
        res, q, dx = _bed(n, PHI0, v=-speed, model=model, t_end=t_end, grain_flux=grain_flux)
        x = (np.arange(n) + 0.5) * dx
        behind = x < 0.5 * front * t_end
        position = x[np.argmax(res.phi < 0.5 * (PHI0 + phi1))]
        heat = (res.conserved[5].sum() - q[5].sum()) * dx
        runs[name] = (np.mean(res.phi[behind]), position / t_end, np.mean(res.sigma[behind]),
                      heat, res)
    sigma1 = sk.stress(phi1, PHI0, PHI_MAX, M0)
    for name in runs:
        phi, fr, sigma = runs[name][:3]
        assert phi == pytest.approx(phi1, rel=2e-4), name
        assert fr == pytest.approx(front, rel=1e-2), name
    assert runs["elastic"][2] == pytest.approx(sigma1, rel=1e-3)
    # the captured front overshoots phi1 by a few 1e-5 (6e-5 at 10 m/s) and phi_m keeps it:
    # behind, the state sits on the unloading line of that phi_m, r times as steep, so
    # sigma is below sigma1 by up to (r - 1) sigma' (phi_m - phi) (measured 1.9e-3 at
    # 10 m/s, 0.5e-3 at 2 m/s); each cell's stress is the law's at its (phi, phi_m)
    res = runs["plastic"][4]
    behind = (np.arange(n) + 0.5) * (0.2 / n) < 0.5 * front * t_end
    assert runs["plastic"][2] == pytest.approx(sigma1, rel=3e-3)
    pm = res.extra["max_packing"]
    assert np.all(pm[behind] >= res.phi[behind])
    assert np.mean(pm[behind]) == pytest.approx(phi1, rel=2e-4)
    assert np.array_equal(res.sigma[behind], [_law(f, m) for f, m in zip(res.phi[behind],
                                                                         pm[behind])])
    # the compacted column (x_f = front t, at phi1) keeps the loop's area as heat
    loop = sk.elastic_energy(phi1, PHI0, PHI_MAX, M0) - _energy(phi1, phi1)
    expected = loop * front * t_end
    extra = runs["plastic"][3] - runs["elastic"][3]
    assert extra == pytest.approx(expected, rel=2e-2)
    # H_p counts every step that loads beyond a cell's phi_m; across the captured front the
    # transport mixes phi_m (volume-weighted), so the mixed grains reload and H_p exceeds
    # the continuum's loop area by the scheme's mixing (measured +0.4 % at 2 m/s, +2.2 % at
    # 10 m/s); the total heat above (the physics) is within 2 % (measured -0.4, -0.3 %)
    assert expected * (1 - 1e-2) < res.extra["plastic_heat"] < expected * (1 + 4e-2)
    assert res.extra["plastic_heat_min"] >= -1e-12 * sigma1


def _release(n=800, t_end=0.2e-3, phi1=0.56, grain_flux="lax_friedrichs"):
    """A bed pre-compressed to phi1 (= phi_m), at rest on the end-wall, its top face free."""
    cells = n // 2
    res, q, dx = _bed(n, phi1, pm=phi1, t_end=t_end, cells=cells, length=0.4,
                      grain_flux=grain_flux)
    return res, dx, cells


@GRAIN_FLUXES
def test_unloading_front_travels_at_sqrt_mu_over_rho_p(grain_flux):
    phi1, t_end = 0.56, 0.2e-3
    res, dx, cells = _release(phi1=phi1, t_end=t_end, grain_flux=grain_flux)
    mu = R * sk.stress_slope(phi1, PHI0, PHI_MAX, M0)
    c_u = np.sqrt(mu / RHO_P)              # 559 m/s: 112 mm in 0.2 ms, 447 cells
    sigma1 = sk.stress(phi1, PHI0, PHI_MAX, M0)
    x = (np.arange(res.phi.size) + 0.5) * dx
    inside = x < cells * dx
    # the front: where the stress crosses sigma1 / 2 (the grains ahead are at rest: the
    # Eulerian front moves at c_u relative to them)
    half = np.argmax(inside & (res.sigma < 0.5 * sigma1))
    measured = cells * dx - x[half]
    predicted = c_u * t_end
    # a captured discontinuity (a linear branch: no fan) is placed to a few cells
    assert abs(measured - predicted) < 3 * dx, (measured, predicted, dx)
    # the elastic law's release is a fan at the loading law's speeds, slower (not this test's
    # target: the plastic front is sqrt(r) faster than the fastest elastic characteristic)
    assert c_u == pytest.approx(np.sqrt(R) * sk.skeleton_speed(phi1, PHI0, PHI_MAX, C_S))
    # behind the front the grains are unloaded to zero stress at phi_z, and keep phi_m
    z = _phi_z(phi1)
    zone = inside & (x > cells * dx - 0.8 * predicted) & (x < cells * dx - 0.2 * predicted)
    # stress-free: measured 2.7e-8 sigma1 (Lax-Friedrichs) and 1.8e-6 sigma1, 1.7 Pa of 0.96
    # MPa (continuous, blind to packing jumps between zero-stress states: the front's tail
    # decays more slowly), whose packing is the closer to phi_z (5.6e-9 against 5.5e-6 off)
    quiet = {"lax_friedrichs": 1e-6, "continuous": 1e-5}[grain_flux]
    assert np.all(res.sigma[zone] < quiet * sigma1)
    assert np.allclose(res.phi[zone], z, rtol=0, atol=2e-5)
    assert np.allclose(res.extra["max_packing"][zone], phi1, rtol=0, atol=1e-5)
    assert res.extra["plastic_heat"] == pytest.approx(0.0, abs=1e-9)


@GRAIN_FLUXES
def test_load_unload_cycle_leaves_the_permanent_compaction_phi_z(grain_flux):
    # grains at 5 m/s onto the end-wall: a loading shock up the bed, reflected at the free
    # top face as an unloading wave; once it has crossed the bed, the grains leave the
    # wall stress-free at the zero-stress packing of the shocked state's branch
    speed, n, length = 5.0, 1200, 0.3
    cells = 400                            # a 100 mm bed
    phi1, front = _rankine_hugoniot(speed)
    c_u = np.sqrt(R * sk.stress_slope(phi1, PHI0, PHI_MAX, M0) / RHO_P)
    t_cycle = cells * length / n * (1.0 / front + 1.0 / c_u)
    res, _, dx = _bed(n, PHI0, v=-speed, t_end=1.5 * t_cycle, length=length, cells=cells,
                      grain_flux=grain_flux)
    z = _phi_z(phi1)
    occupied = res.phi > 0.0
    first = np.argmax(occupied)
    last = occupied.size - np.argmax(occupied[::-1])
    # the upper three quarters (the wall can't pull: where the unloading wave met it the
    # grains left it in a loosening zone, 60 cells when smeared by the scheme)
    core = slice(first + 100, last - 20)
    sigma1 = sk.stress(phi1, PHI0, PHI_MAX, M0)
    # stress-free: ripples of 0 (Lax-Friedrichs) and up to 6.4 Pa, 1.1e-5 sigma1 in 65 of 280
    # cells (continuous: a patch left on its unloading line, which the flux does not diffuse)
    quiet = {"lax_friedrichs": 1e-5, "continuous": 2e-5}[grain_flux]
    assert np.all(res.sigma[core] < quiet * sigma1)
    assert np.all(res.v[core] > 0.0)                          # leaving the wall
    pm = res.extra["max_packing"][core]
    assert np.median(pm) == pytest.approx(phi1, abs=2e-3 * (phi1 - PHI0))
    # the permanent compaction: phi_z of phi1 within the front's overshoot of phi_m
    # (1.2e-3 of phi1 - phi0), and of each cell's own phi_m closer still
    assert np.median(res.phi[core]) == pytest.approx(z, abs=2e-3 * (phi1 - PHI0))
    assert np.median(np.abs(res.phi[core] - [_phi_z(m) for m in pm])) < 2e-4 * (phi1 - PHI0)
    assert z - PHI0 > 0.8 * (phi1 - PHI0)                     # most of it stays
    # the elastic law gives it all back: the bed leaves at its initial packing
    el, _, _ = _bed(n, PHI0, v=-speed, t_end=1.5 * t_cycle, length=length, cells=cells,
                    model=ELASTIC, grain_flux=grain_flux)
    occ = el.phi > 0.0
    f0, f1 = np.argmax(occ), occ.size - np.argmax(occ[::-1])
    assert np.median(el.phi[f0 + 20:f1 - 20]) == pytest.approx(PHI0, abs=1e-3 * (phi1 - PHI0))


@GRAIN_FLUXES
def test_closed_box_plastic_conserves_energy_to_round_off_with_drag_and_heat(grain_flux):
    n, dx = 120, 1e-3
    x = (np.arange(n) + 0.5) / n
    p = 1.0e5 * (1.0 + 0.8 * np.exp(-((x - 0.3) / 0.05) ** 2))
    rho = p / (gas.R_AIR * T0)
    phi = 0.54 + 0.004 * np.exp(-((x - 0.7) / 0.08) ** 2)
    pm = phi + 0.003 * np.exp(-((x - 0.4) / 0.1) ** 2)
    skel = Skeleton(n, phi, 0.45e-3, 7410.0, 449.0, 300.0, phi0=0.54)
    v0 = 0.5 * np.sin(6.0 * x)
    mdl = Model(drag="ergun", heat_exchange="colburn", nusselt_floor="2",
                skeleton_law="plastic", wall_friction=0.3)
    q = initial_conserved(rho, 0.0, p, skel, v0, T0 + 20.0 * x, unloading=R, max_packing=pm)
    res = run(rho, np.zeros(n), p, dx, 3e-3, skeleton=skel, solid_v=v0, solid_T=T0 + 20.0 * x,
              solid_max_packing=pm, bc_right="wall", model=mdl,
              numerics=Numerics(grain_flux=grain_flux))
    e = res.conserved
    assert abs(e[0].sum() / q[0].sum() - 1) < 1e-14 and abs(e[3].sum() / q[3].sum() - 1) < 1e-14
    assert abs((e[2].sum() + e[5].sum()) / (q[2].sum() + q[5].sum()) - 1) < 1e-14
    assert res.extra["plastic_heat"] > 0.0
    assert res.extra["plastic_heat_min"] >= -1e-9
    # phi_m only grows, and never lies below phi
    assert np.all(res.extra["max_packing"][res.phi > 0] >= res.phi[res.phi > 0])
    # s3 = phi phi_m is transported conservatively and only grows (the max on loading)
    occ = res.phi > 0
    assert np.sum(res.phi[occ] * res.extra["max_packing"][occ]) >= np.sum(phi * pm) * (1 - 1e-14)


@GRAIN_FLUXES
def test_a_bed_at_rest_under_gravity_stays_at_rest_with_the_plastic_law(grain_flux):
    # (this was a strict xfail: round-off "unloading" put cells on the r-times steeper line,
    # whose face states then differed from their neighbours' at equal stress, and the
    # Lax-Friedrichs packing dissipation amplified it, 0.05 m/s in 5 ms. A loading cell's
    # face states now follow the loading curve (grains.face_top), and a phi_m within 1e-12
    # of phi is phi (grains.cell_max_packing): the bed stays at rest, also over 50 ms)
    # N4 138 mm on the end-wall in its hydrostatic state (on the loading branch, phi_m = phi),
    # drag and heat exchange on, 5 ms: the reconstruction inverts the cell's own branch
    from shockbed.models.deformable import hydrostatic_packing
    rho_p, d, cp, phi0, g, dx, n, layer, t_end = 7410.0, 0.45e-3, 449.0, 0.6, 9.81, 0.5e-3, \
        400, 276, 5e-3
    p0 = 1.0e5
    phi = hydrostatic_packing(layer, phi0, rho_p, C_S, g, dx)
    skel = Skeleton(layer, phi, d, rho_p, cp, C_S, phi0=phi0)
    res = run(np.full(n, p0 / (gas.R_AIR * T0)), np.zeros(n), np.full(n, p0), dx, t_end,
              skeleton=skel, solid_T=T0, gravity=g, bc_right="wall",
              model=Model(skeleton_law="plastic"), numerics=Numerics(grain_flux=grain_flux))
    # the drift one ulp of the stress gives in t_end, with the unloading line r times as steep
    v_ulp = R * rho_p * C_S ** 2 * np.spacing(PHI_MAX) * t_end / (dx * rho_p * phi0)
    assert res.steps > 2000
    assert np.max(np.abs(res.v)) < 20 * v_ulp
    assert np.max(np.abs(res.phi[:layer] - phi)) < 1e-11
    assert np.all(res.phi[layer:] == 0.0)
    assert np.max(np.abs(res.p / p0 - 1.0)) < 1e-12
    assert abs(res.extra["plastic_heat"]) < 1e-9
