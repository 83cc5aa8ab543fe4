"""The filtration level (shockbed.models.filtration) against analytic limits and the full model."""

import math

import numpy as np
import pytest

from shockbed import exact, gas
from shockbed.models import filtration
from shockbed.scene import Scene
from shockbed.simulate import simulate

from helpers.grids import centres

EPS, D, P0, T0 = 0.4, 0.45e-3, 1.0e5, 293.0


def _step_run(law, dp=200.0, t_end=2.0e-3, n=500, length=0.5, dt=5e-6, ergun_b=0.0):
    dx, x = centres(n, length)
    res = filtration.run(np.full(n, P0), dx, t_end, dt, eps=EPS, d=D, ergun_b=ergun_b,
                         T_solid=T0, law=law, drive=([0.0, 1.0], [P0 + dp, P0 + dp]))
    f = D ** 2 * EPS ** 3 / (180.0 * (1.0 - EPS) ** 2)
    diffusivity = exact.filtration_diffusivity(f, P0, EPS, float(gas.viscosity(T0)))
    return res, length - x, diffusivity


def test_linear_darcy_limit_matches_the_isothermal_erfc_solution():
    dp, t_end = 200.0, 2.0e-3          # 0.2 % step: the linearisation error is ~ dp/p0
    res, depth, d_iso = _step_run("isothermal", dp, t_end)
    iso = exact.darcy_filtration(depth, t_end, P0, dp, d_iso)
    adiabatic = exact.darcy_filtration(depth, t_end, P0, dp, gas.GAMMA * d_iso)
    assert np.max(np.abs(res.p - iso)) < 0.01 * dp
    # the comparison can tell the gas laws apart
    assert np.max(np.abs(res.p - adiabatic)) > 0.05 * dp
    assert res.p[0] - P0 < 1e-3 * dp           # semi-infinite: the front has not arrived


def test_polytropic_law_gives_the_adiabatic_diffusivity():
    dp, t_end = 200.0, 2.0e-3
    res, depth, d_iso = _step_run("polytropic", dp, t_end)
    adiabatic = exact.darcy_filtration(depth, t_end, P0, dp, gas.GAMMA * d_iso)
    assert np.max(np.abs(res.p - adiabatic)) < 0.01 * dp


def test_bdf2_is_second_order_in_time():
    n, length, t_end = 100, 0.1, 1.0e-3
    dx = length / n
    tt = np.linspace(0.0, t_end, 2001)
    drive = (tt, P0 + 5.0e3 * np.sin(0.5 * np.pi * tt / t_end) ** 2)   # smooth, starts flat

    def final(dt):
        return filtration.run(np.full(n, P0), dx, t_end, dt, eps=EPS, d=D, ergun_b=1.8,
                              T_solid=T0, drive=drive).p
    ref = final(0.25e-6)
    errors = np.array([np.max(np.abs(final(dt) - ref)) for dt in (20e-6, 10e-6, 5e-6)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 1.7), orders


def test_column_mode_relaxes_to_the_rigid_wall_state_and_conserves_mass():
    """A shallow permeable layer under the incident state fills up: p -> p5 and u_s -> 0."""
    s2 = gas.normal_shock(1.3, P0, T0)
    s5, _, _ = gas.reflected_shock(1.3, P0, T0)
    n, length, t_end, dt = 40, 0.010, 0.03, 5e-6
    dx = length / n
    res = filtration.run(np.full(n, P0), dx, t_end, dt, eps=0.39, d=3.33e-3, T_solid=T0,
                         column=s2)
    assert res.history[-1, 1] == pytest.approx(s5.p, rel=1e-6)
    assert np.max(np.abs(res.p / s5.p - 1.0)) < 1e-6
    rt = gas.R_AIR * T0
    gained = 0.39 * dx * np.sum(res.p - P0) / rt
    # BDF2's discrete balance: the mass flux of step k enters with the BDF2 weights; the
    # trapezoid of the history agrees to the order of the time error
    inflow = np.trapezoid(res.history[:, 2], res.history[:, 0])
    assert inflow == pytest.approx(gained, rel=2e-3)


def test_wave_relation_of_the_column():
    s2 = gas.normal_shock(1.3, P0, T0)
    s5, _, _ = gas.reflected_shock(1.3, P0, T0)
    u, rho, du, drho = filtration.wave_state(s5.p, s2.rho, s2.u, s2.p, s2.a, gas.GAMMA)
    assert abs(u) < 1e-9 * s2.u                        # rigid-wall reflection: at rest at p5
    assert rho == pytest.approx(s5.rho, rel=1e-12)     # with the Hugoniot density
    u, rho, _, _ = filtration.wave_state(s2.p, s2.rho, s2.u, s2.p, s2.a, gas.GAMMA)
    assert u == pytest.approx(s2.u) and rho == pytest.approx(s2.rho)
    # a rarefaction below p2 speeds the flow towards the wall up; du/dp < 0 throughout
    for p in (0.7 * s2.p, 1.2 * s2.p, 1.0 * s5.p):
        u_a = filtration.wave_state(p, s2.rho, s2.u, s2.p, s2.a, gas.GAMMA)
        u_b = filtration.wave_state(p * (1 + 1e-7), s2.rho, s2.u, s2.p, s2.a, gas.GAMMA)
        assert (u_b[0] - u_a[0]) / (p * 1e-7) == pytest.approx(u_a[2], rel=1e-4)
        assert u_a[2] < 0


def _surface_history(full):
    """The surface pressure of a full run, recorded by a probe moved to the surface."""
    t = full.time.values
    return t[t >= 0], full.pressure.sel(probe="T1").values[t >= 0]


def test_filtration_level_against_the_full_model_late_in_a_scene():
    """N4, L = 37 mm: driven by the full model's surface pressure (a probe in the last layer
    cell), the isothermal filtration equation reproduces the end-wall pressure once the
    filtration dominates; early on the full model's gas is warmer than the solid (finite
    heat exchange) and the difference is a few per cent. The adiabatic law is far worse:
    the comparison discriminates. Driven by its own column relation (the production
    level) it stays close on average."""
    base = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 37.0,
                                   "numerics.cells_per_mm": 2.0, "output.t_end_ms": 3.0,
                                   "probes.T1_mm": 37.0})
    full = simulate(base)
    t_s, p_s = _surface_history(full)
    n = 74
    dx = 0.037 / n
    scale = full.p5 - full.p1
    t4_full = full.pressure.sel(probe="T4").values[full.time.values >= 0]

    def error(law):
        driven = filtration.run(np.full(n, P0), dx, 3.0e-3, 5e-6, eps=0.40, d=0.45e-3,
                                T_solid=T0, law=law, drive=(t_s, p_s), probe_cells=[0],
                                probe_weights=[0.0], sample_times=t_s)
        return np.abs(driven.samples[0, 0, :] - t4_full) / scale

    iso, adiabatic = error("isothermal"), error("polytropic")
    late = t_s >= 2.0e-3
    assert iso[late].max() < 0.005
    assert iso[-1] < 0.001
    assert iso.max() < 0.04
    mid = (t_s > 0.5e-3) & (t_s < 1.5e-3)
    assert adiabatic[mid].max() > 5 * iso[mid].max()
    own = simulate(base.with_overrides({"model.equations": "filtration"}))
    err_own = np.abs(own.pressure.sel(probe="T4").values[full.time.values >= 0] - t4_full)
    assert err_own.mean() / scale < 0.01
    # and it does far less work (counted, not timed: its speed is a benchmark's business):
    # every Picard sweep updates each layer cell once, every full-model step each cell
    sweeps = own.attrs["picard_iterations"] * own.attrs["cells"]
    assert sweeps < 0.2 * full.attrs["steps"] * full.attrs["cells"]


def test_filtration_scene_has_the_run_file_schema():
    base = Scene().with_overrides({"layer.material": "N2", "layer.depth_mm": 84.0,
                                   "numerics.cells_per_mm": 1.0, "output.t_end_ms": 1.0})
    euler = simulate(base)
    filt = simulate(base.with_overrides({"model.equations": "filtration"}))
    assert list(filt.probe.values) == list(euler.probe.values)
    assert np.array_equal(filt.time.values, euler.time.values)
    assert filt.attrs["model_equations"] == "filtration" and filt.attrs["probes_not_covered"] == "T1"
    assert np.all(np.isfinite(filt.pressure.values))
    # G: ambient, then p2 behind the incident shock, then the reflected state above p2
    g = filt.pressure.sel(probe="G").values
    assert g[0] == pytest.approx(filt.p1) and g[-1] > filt.p2
    plateau = g[(filt.time.values > -1e-4) & (filt.time.values < 0)]
    assert np.allclose(plateau, filt.p2)


@pytest.mark.parametrize("overrides, key", [
    ({"model.equations": "filtration", "model.drag": "none"}, "drag"),
    ({"model.equations": "filtration", "model.energy_source": "paper"}, "energy"),
    ({"model.equations": "filtration", "geometry.tube": "shock_tube"}, "shock_tube"),
])
def test_filtration_level_refuses_what_it_cannot_model(overrides, key):
    with pytest.raises(ValueError, match=key):
        Scene().with_overrides(overrides)


def test_coefficients_are_ergun_in_superficial_velocity():
    mu = float(gas.viscosity(T0))
    a, b = filtration.coefficients(EPS, D, mu, 180.0, 1.8)
    f = D ** 2 * EPS ** 3 / (180.0 * (1.0 - EPS) ** 2)
    assert a == pytest.approx(mu / f, rel=1e-12)
    # the interstitial Forchheimer rate B (1-eps)/(eps d) |V| V, with V = U / eps
    u = 2.0
    rho = 1.2
    assert b * rho * u * u == pytest.approx(1.8 * (1 - EPS) / (EPS * D) * rho * (u / EPS) ** 2,
                                            rel=1e-12)
    assert math.isfinite(a) and b > 0
