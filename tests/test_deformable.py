"""Verification of the deformable-skeleton level (shockbed.models.deformable, numerics.skeleton).

Rest states, round-off conservation in a closed box, the linear skeleton wave
and its observed order, Biot's dispersion of the fast and slow waves, the
Rankine-Hugoniot compaction front, the rigid limit and the stops on a bad
packing.
"""

import json

import numpy as np
import pytest

from shockbed import gas
from shockbed.models import SimulationError, deformable, euler
from shockbed.models.deformable import PHI_MAX, Skeleton, initial_conserved, run
from shockbed.numerics import skeleton as sk
from shockbed.scene import Model, Scene
from shockbed.simulate import simulate

from helpers.grids import centres

P0, T0 = 1.0e5, 293.0
RHO0 = P0 / (gas.R_AIR * T0)
NO_SOURCES = Model(drag="none", heat_exchange="none")
RHO_P, CP_S, D = 960.0, 775.0, 1.67e-3     # N2's grains


def test_stress_law_slope_energy_and_limit():
    phi0, c_s = 0.54, 200.0
    m0 = RHO_P * c_s ** 2
    assert sk.stress(phi0, phi0, PHI_MAX, m0) == 0.0 and sk.stress(0.5, phi0, PHI_MAX, m0) == 0.0
    h = 1e-7
    assert sk.stress(phi0 + h, phi0, PHI_MAX, m0) / h == pytest.approx(m0, rel=1e-5)
    assert sk.skeleton_speed(phi0 + 1e-12, phi0, PHI_MAX, c_s) == pytest.approx(c_s, rel=1e-9)
    assert sk.stress(PHI_MAX - 1e-9, phi0, PHI_MAX, m0) > 1e3 * sk.stress(0.6, phi0, PHI_MAX, m0)
    # d(rho_p phi e_s)/dphi = rho_p e_s + sigma / phi, with rho_p phi e_s = elastic_energy
    for phi in (0.5401, 0.55, 0.6, 0.63):
        e = sk.elastic_energy(phi, phi0, PHI_MAX, m0)
        de = (sk.elastic_energy(phi + 1e-7, phi0, PHI_MAX, m0)
              - sk.elastic_energy(phi - 1e-7, phi0, PHI_MAX, m0)) / 2e-7
        assert de == pytest.approx(e / phi + sk.stress(phi, phi0, PHI_MAX, m0) / phi, rel=1e-6)


def _layer_at_rest(phi, n=160, model=Model(), t_end=2e-3):
    ns = len(phi)
    skel = Skeleton(ns, phi, D, RHO_P, CP_S, 200.0, phi0=0.54)
    return run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), 1e-3, t_end, skeleton=skel,
               model=model, solid_T=T0)


def test_uniform_layer_in_uniform_gas_stays_at_rest_exactly():
    res = _layer_at_rest(np.full(60, 0.54))
    assert res.steps > 500
    assert np.all(res.u == 0.0) and np.all(res.v == 0.0) and np.all(res.phi[:60] == 0.54)
    assert np.all(res.phi[60:] == 0.0)          # no grain left the free surface
    assert np.all(res.p == res.p[0])


def test_nonuniform_porosity_at_uniform_pressure_stays_at_rest():
    # loose everywhere (sigma = 0) but with strong porosity gradients and a surface jump
    x = np.arange(60)
    phi = 0.45 + 0.05 * np.sin(0.4 * x) * (x > 10) + 0.03 * (x < 20)   # <= 0.53 < phi0
    res = _layer_at_rest(phi)
    # round-off only: p = (gamma-1) E / eps rounds differently in each cell
    assert np.max(np.abs(res.u)) < 1e-10 and np.max(np.abs(res.v)) < 1e-11
    assert np.max(np.abs(res.p / P0 - 1.0)) < 1e-13
    assert np.max(np.abs(res.phi[:60] - phi)) < 1e-15 and np.all(res.phi[60:] == 0.0)


@pytest.fixture(scope="module")
def closed_box():
    n = 120
    x = (np.arange(n) + 0.5) / n
    p = P0 * (1.0 + 0.8 * np.exp(-((x - 0.3) / 0.05) ** 2))
    rho = p / (gas.R_AIR * T0)
    phi = 0.54 + 0.004 * np.exp(-((x - 0.7) / 0.08) ** 2)      # compressed bump
    skel = Skeleton(n, phi, 0.45e-3, 7410.0, 449.0, 300.0, phi0=0.54)
    v0 = 0.5 * np.sin(6.0 * x)
    state = dict(rho=rho, u=np.zeros(n), p=p, skeleton=skel, solid_v=v0, solid_T=T0 + 20.0 * x)
    return n, 1e-3, state


def test_closed_box_conserves_each_mass_momentum_and_energy(closed_box):
    n, dx, state = closed_box

    q0, q1, q2, s0, s1, s2 = initial_conserved(state["rho"], state["u"], state["p"],
                                               state["skeleton"], state["solid_v"],
                                               state["solid_T"])
    res = run(state["rho"], state["u"], state["p"], dx, 3e-3, skeleton=state["skeleton"],
              solid_v=state["solid_v"], solid_T=state["solid_T"], bc_right="wall",
              model=Model(drag="ergun", heat_exchange="colburn", nusselt_floor="2"))
    e0, e1, e2, t0, t1, t2 = res.conserved
    assert res.steps > 1000
    assert abs(e0.sum() / q0.sum() - 1) < 1e-14 and abs(t0.sum() / s0.sum() - 1) < 1e-14
    # momentum: the change equals the wall impulses (the walls push on gas and grains)
    left, right, grid, weight = res.impulse
    assert grid == 0.0 and weight == 0.0
    change = (e1.sum() + t1.sum() - q1.sum() - s1.sum()) * dx
    assert abs(change + right - left) < 1e-13 * abs(left)
    assert abs(change) > 1e-4 * abs(left)            # the walls did act
    # energy: gas + grain kinetic + elastic (q2) + solid thermal (s2); heat did move
    assert abs((e2.sum() + t2.sum()) / (q2.sum() + s2.sum()) - 1) < 1e-14
    assert abs(t2.sum() - s2.sum()) > 1e-6 * s2.sum() * 1e-3


def test_closed_tube_with_the_layer_surface_conserves_to_round_off():
    # a pressure step above the layer, both ends closed: the surface jump solver, the
    # jump's force on the top grains and the free surface must keep the balances exact
    # (this test asserted the lid's contacts before the free surface replaced the lid:
    # now the rebound lifts the surface above its initial height instead)
    n, nl, dx = 300, 100, 0.5e-3
    x = (np.arange(n) + 0.5) * dx
    p = np.where(x > 0.1, 2.5e5, 1e5)
    rho = p / (gas.R_AIR * np.where(x > 0.1, 350.0, 293.0))
    skel = Skeleton(nl, 0.54, D, RHO_P, CP_S, 200.0)

    q = initial_conserved(rho, 0.0, p, skel, None, T0)
    res = run(rho, np.zeros(n), p, dx, 2e-3, skeleton=skel, solid_T=T0, bc_right="wall",
              sample_dt=1e-5)
    e = res.conserved
    assert abs(e[0].sum() / q[0].sum() - 1) < 1e-14 and abs(e[3].sum() / q[3].sum() - 1) < 1e-14
    left, right, grid, weight = res.impulse
    change = (e[1].sum() + e[4].sum() - q[1].sum() - q[4].sum()) * dx
    assert abs(change - (left - right + grid + weight)) < 1e-13 * left
    assert abs((e[2].sum() + e[5].sum()) / (q[2].sum() + q[5].sum()) - 1) < 1e-14
    assert np.nanmax(res.faces[1]) > nl * dx + 0.1 * dx     # the rebound rose past the surface
    assert np.count_nonzero(e[3][nl:]) > 0


def _coupled_speed(phi, c_s, rho=RHO0, p=P0):
    """Root near c_s of (c^2 - a^2)(c^2 - c_s^2) = delta a^2 c^2 (linear waves, no drag)."""
    a2 = gas.GAMMA * p / rho
    delta = rho * phi / (RHO_P * (1 - phi))
    b = a2 + c_s ** 2 + delta * a2
    roots = np.sqrt([(b - np.sqrt(b * b - 4 * a2 * c_s ** 2)) / 2,
                     (b + np.sqrt(b * b - 4 * a2 * c_s ** 2)) / 2])
    return roots[np.argmin(abs(roots - c_s))]


def _skeleton_wave(cells_per_m, t_end=1.2e-3, length=0.6, c_s=200.0):
    """A right-going linear skeleton pulse (eigenvector of the coupled system, drag off).

    Returns (x, the run's result, the exact packing change at t_end, the coupled speed,
    the dry skeleton's speed, the base packing); tests/test_subcycling.py runs it at 1600 m/s.
    """
    n = int(round(length * cells_per_m))
    dx, x = centres(n, length)
    phi0, base = 0.54, 0.54 + 2e-5
    c_b = sk.skeleton_speed(base, phi0, PHI_MAX, c_s)
    c = _coupled_speed(base, c_b)
    shape = lambda xx: 1e-6 * np.exp(-((xx - 0.15) / 0.03) ** 2)
    dphi = shape(x)
    v = c * dphi / base
    dp = RHO_P * (c * c - c_b * c_b) * v / c
    u = dp / (RHO0 * c)
    rho = RHO0 + dp / (gas.GAMMA * P0 / RHO0)
    skel = Skeleton(n, base + dphi, D, RHO_P, CP_S, c_s, phi0=phi0)
    res = run(rho, u, P0 + dp, dx, t_end, skeleton=skel, solid_v=v, solid_T=T0,
              model=NO_SOURCES, bc_right="transmissive")
    return x, res, shape(x - c * t_end), c, c_b, base


def test_linear_skeleton_wave_speed_and_observed_order():
    errors = []
    for cells in (500, 1000, 2000):
        x, res, exact, c, c_b, base = _skeleton_wave(cells)
        dphi = res.phi - base
        errors.append(np.mean(np.abs(dphi - exact)) / np.mean(exact))
        if cells == 2000:
            centroid = np.sum(x * dphi) / np.sum(dphi)
            speed = (centroid - 0.15) / 1.2e-3
            assert speed == pytest.approx(200.0, rel=1e-2)       # the scene field's meaning
            assert speed == pytest.approx(c, rel=1e-3)           # the coupled linear speed
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 2e-3
    assert np.all(order > 1.8), (errors, order)


def _standing_mode_matrix(k, phi, c_s, K):
    """Real 4x4 system of the amplitudes (P, U, V, Phi) of p, u ~ cos/sin(kx) modes."""
    eps = 1.0 - phi
    rc2 = gas.GAMMA * P0
    return np.array([
        [0.0, -rc2 * k, -rc2 * phi / eps * k, 0.0],
        [k / RHO0, -K / (RHO0 * eps), K / (RHO0 * eps), 0.0],
        [k / RHO_P, K / (RHO_P * phi), -K / (RHO_P * phi), RHO_P * c_s ** 2 * k / (RHO_P * phi)],
        [0.0, 0.0, -phi * k, 0.0]])


def _biot_rates(mode, c_s=200.0):
    """Measured and predicted (phase speed, damping rate) of the ``fast`` or ``slow``
    standing mode, and the fewest grain steps per gas step of the run's segments."""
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
    j = pick[0] if mode == "fast" else pick[2]
    assert abs(lam[j].imag) > abs(lam[j].real)      # both waves propagate at this k
    X = 10.0 * np.real(vec[:, j] / vec[0, j])       # 10 Pa: linear, far from sigma's kink
    assert np.all(np.abs(X[3]) < 1e-4)
    dphi = X[3] * np.cos(k * x)
    p = P0 + X[0] * np.cos(k * x)
    rho = RHO0 * (p / P0) ** (1 / gas.GAMMA)
    period = 2 * np.pi / abs(lam[j].imag)
    t_end = min(3 * period, 2.0 / abs(lam[j].real))
    times = np.linspace(0, t_end, 31)
    zs, sub = [], []
    left = np.linalg.inv(vec)[j]
    # one run continued from sample to sample (not 30 runs from t = 0: 1/15 of the steps)
    state = (rho, X[1] * np.sin(k * x), p, base + dphi, X[2] * np.sin(k * x), T0)
    for t0, t in zip(times[:-1], times[1:]):
        rho_i, u_i, p_i, phi_i, v_i, ts_i = state
        res = run(rho_i, u_i, p_i, dx, t - t0,
                  skeleton=Skeleton(n, phi_i, d, RHO_P, CP_S, c_s, phi0=phi0),
                  solid_v=v_i, solid_T=ts_i, bc_right="wall",
                  model=Model(drag="darcy", heat_exchange="none"))
        state = (res.rho, res.u, res.p, res.phi, res.v, res.solid_T)
        sub.append(res.substeps / res.steps)
        proj = np.array([np.sum((res.p - P0) * np.cos(k * x)), np.sum(res.u * np.sin(k * x)),
                         np.sum(res.v * np.sin(k * x)),
                         np.sum((res.phi - base) * np.cos(k * x))]) * 2 / n
        zs.append(left @ proj)
    zs = np.array(zs)
    phase = np.unwrap(np.angle(zs))
    rate_imag = np.polyfit(times[1:], phase, 1)[0]
    rate_real = np.polyfit(times[1:], np.log(np.abs(zs)), 1)[0]
    return (abs(rate_imag) / k, rate_real), (abs(lam[j].imag) / k, lam[j].real), min(sub)


@pytest.mark.parametrize("mode", ["fast", "slow"])
def test_biot_fast_and_slow_waves_with_drag(mode):
    """Phase speed and damping of the standing modes against the linear (Biot) dispersion.

    Biot's low-frequency theory with incompressible grains, an ideal gas
    (adiabatic), no added mass and Darcy friction is the linearisation of
    these equations; the 4x4 eigenvalues give its temporal dispersion.
    """
    (speed, damping), (speed_biot, damping_biot), _ = _biot_rates(mode)
    assert speed == pytest.approx(speed_biot, rel=2e-2)
    assert damping == pytest.approx(damping_biot, rel=2e-2)


def _rankine_hugoniot(phi0, speed, c_s, rho_p):
    """Packing and front speed of the compaction shock a piston at ``speed`` drives."""
    m0 = rho_p * c_s ** 2
    lo, hi = phi0 + 1e-12, PHI_MAX - 1e-12
    f = lambda ph: sk.stress(ph, phi0, PHI_MAX, m0) * (ph - phi0) - rho_p * phi0 * ph * speed ** 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(mid) < 0 else (lo, mid)
    phi1 = 0.5 * (lo + hi)
    return phi1, phi0 * speed / (phi1 - phi0)


def _piston(speed):
    """(measured packing, front speed, stress behind) and the Rankine-Hugoniot values."""
    # gas at 1 Pa: its pressure force is ~1e-5 of the stress; no drag
    n, length = 800, 0.2
    dx = length / n
    phi0, c_s, rho_p = 0.54, 200.0, 960.0
    p_gas = 1.0
    skel = Skeleton(n, phi0, D, rho_p, CP_S, c_s)
    t_end = 0.5e-3
    res = run(np.full(n, p_gas / (gas.R_AIR * T0)), np.zeros(n), np.full(n, p_gas), dx, t_end,
              skeleton=skel, solid_v=-speed, solid_T=T0, model=NO_SOURCES,
              bc_right="transmissive")
    phi1, front = _rankine_hugoniot(phi0, speed, c_s, rho_p)
    x = (np.arange(n) + 0.5) * dx
    behind = x < 0.5 * front * t_end
    # front position: where phi crosses the mean of the two states
    position = x[np.argmax(res.phi < 0.5 * (phi0 + phi1))]
    sigma1 = sk.stress(phi1, phi0, PHI_MAX, rho_p * c_s ** 2)
    return ((np.mean(res.phi[behind]), position / t_end, np.mean(res.sigma[behind])),
            (phi1, front, sigma1))


@pytest.mark.parametrize("speed", [2.0, 10.0])
def test_piston_on_the_skeleton_alone_follows_rankine_hugoniot(speed):
    (phi, front, sigma), (phi_rh, front_rh, sigma_rh) = _piston(speed)
    assert phi == pytest.approx(phi_rh, rel=2e-4)
    assert front == pytest.approx(front_rh, rel=1e-2)
    assert sigma == pytest.approx(sigma_rh, rel=1e-3)


def _deformable_scene(scene, c_s):
    """Probe names and the run of a scene's tube at the deformable level (many grain sub-cycles).

    The rigid layer is held in place; a stiff skeleton is held the same way by the
    end-wall and a grid at its top face (what the lid did before the free surface: a
    skeleton that bears no tension, with a free top, is lifted by the reflected wave's
    pressure gradient however stiff it is, ~1 m/s within 0.3 ms here without drag).
    """
    setup = deformable.build(scene.with_overrides({"model.skeleton": "deformable",
                                                   "model.skeleton_wave_speed": c_s}))
    tube = setup.tube
    res = run(*tube.state, tube.dx, tube.t_hit + scene.output.t_end_ms * 1e-3,
              skeleton=setup.skeleton, max_sub=1000, support=tube.n_layer,
              **euler.run_arguments(tube))
    names = tube.probes[0]
    return names, res


def _trace_gap(scene, c_s):
    """Largest and mean difference of G, T3, T4 from the rigid run, in units of p5 - p1."""
    rigid = simulate(scene)
    names, res = _deformable_scene(scene, c_s)
    gaps = [np.abs(res.samples[names.index(pr), 0] - rigid.pressure.sel(probe=pr).values)
            for pr in ("G", "T3", "T4")]
    scale = rigid.attrs["p5"] - rigid.attrs["p1"]
    return max(g.max() for g in gaps) / scale, max(g.mean() for g in gaps) / scale


RIGID_LIMIT = {"layer.material": "N2", "layer.depth_mm": 22.0, "numerics.cells_per_mm": 2.0,
               "output.t_end_ms": 1.0}


def test_very_stiff_skeleton_reproduces_the_rigid_traces_without_sources():
    # the gas dynamics alone: the gap closes like the grains' displacement, 1/c_s^2
    scene = Scene().with_overrides({**RIGID_LIMIT, "model.drag": "none",
                                    "model.heat_exchange": "none"})
    gaps = [_trace_gap(scene, c_s)[0] for c_s in (2e4, 2e5)]
    assert gaps[1] < 2e-5 and gaps[1] < 0.1 * gaps[0], gaps


def test_very_stiff_skeleton_reproduces_the_rigid_traces_with_drag_and_heat():
    # with drag and heat exchange the traces agree to 3e-6 (p5 - p1) on average; the
    # largest gap, 1e-3, is a sub-sample shift of the steep fronts (one 2 us sample
    # there changes p by 0.26 (p5 - p1)) that does not close with c_s or the grid
    scene = Scene().with_overrides(RIGID_LIMIT)
    largest, mean = _trace_gap(scene, 2e5)
    assert mean < 1e-5 and largest < 2e-3


def _rigid_gap(a, b):
    """Largest and mean difference of G, T3, T4 between two rigid runs, in p5 - p1."""
    scale = b.attrs["p5"] - b.attrs["p1"]
    gaps = [np.abs(a.pressure.sel(probe=pr).values - b.pressure.sel(probe=pr).values) / scale
            for pr in ("G", "T3", "T4")]
    return max(g.max() for g in gaps), max(g.mean() for g in gaps)


def test_the_rigid_limit_gap_is_below_the_rigid_schemes_own_front_resolution():
    # why the 1e-3 gap at the steep fronts does not close: it is a difference of two
    # discretisations of the drag and heat sources at a front (drag alone gives 1.3e-3,
    # heat alone 1.0e-3, neither 1e-5), and the rigid scheme's own traces move more at
    # the fronts under a change of the same order, CFL 0.8 -> 0.78 (2.5 % shorter
    # steps): 4.0e-3, 6.9e-3, 5.4e-3 at 1, 2, 4 cells/mm, never shrinking, while the
    # mean gap is 1e-5 (a front's position within a 2 us sample shifts by a fraction of
    # a cell's crossing time, the pointwise error of a captured front is O(1) there)
    scene = Scene().with_overrides(RIGID_LIMIT)
    rigid = simulate(scene)
    own_largest, own_mean = _rigid_gap(simulate(scene.with_overrides({"numerics.cfl": 0.78})),
                                       rigid)
    largest, mean = _trace_gap(scene, 2e5)
    assert own_largest > 3e-3                        # the scheme's own front resolution
    assert largest < 0.5 * own_largest, (largest, own_largest)
    assert mean < own_mean, (mean, own_mean)


def test_bad_packing_stops_the_run_with_time_cell_and_state():
    # grains hitting the end-wall at 100 m/s pack beyond the law's limit within a step
    n = 200
    with pytest.raises(SimulationError, match=r"packing out of range at t = \S+ s \(step \d+\) "
                                              r"in cell 0 .*solid fraction 1 - eps = 0\.6\d+ "
                                              r"left \(0, 0.64\)"):
        run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), 1e-3, 2e-3,
            skeleton=Skeleton(n, 0.54, D, RHO_P, CP_S, 200.0), solid_v=-100.0,
            model=NO_SOURCES)
    with pytest.raises(ValueError, match=r"packing 1 - eps = 0.66 must lie in \(0, phi_max"):
        run(np.full(20, RHO0), np.zeros(20), np.full(20, P0), 1e-3, 1e-4,
            skeleton=Skeleton(10, 0.66, D, RHO_P, CP_S))


@pytest.mark.parametrize("key, value", [("energy_source", "paper")])
def test_options_the_level_does_not_implement_are_refused(key, value):
    with pytest.raises(ValueError, match=f"model.{key}"):
        run(np.full(20, RHO0), np.zeros(20), np.full(20, P0), 1e-3, 1e-4,
            skeleton=Skeleton(10, 0.54, D, RHO_P, CP_S), model=Model(**{key: value}))


def test_a_deformable_scene_round_trips_through_simulate_and_its_file(tmp_path):
    from shockbed.io import read_dataset, write_dataset

    scene = Scene().with_overrides({"layer.material": "N4", "layer.depth_mm": 37.0,
                                    "numerics.cells_per_mm": 1.0, "output.t_end_ms": 1.0,
                                    "output.field": True, "output.field_dx_mm": 2.0,
                                    "model.skeleton": "deformable"})
    back = read_dataset(write_dataset(simulate(scene), tmp_path / "run.nc"))
    assert Scene.from_dict(json.loads(back.attrs["scene"])) == scene
    assert back.attrs["skeleton_wave_speed_m_s"] == 200.0
    assert "BEYOND THE PAPER" in back.attrs["assumptions"] and "ASSUMED" in back.attrs["assumptions"]
    stress = back.wall_stress
    assert stress.dims == ("time",) and stress.attrs["units"] == "Pa" and "T5" in stress.attrs["long_name"]
    t4 = back.pressure.sel(probe="T4").values
    # T5 = p + sigma >= T4 (the stress is never a tension); the grains do get compressed
    assert np.all(stress.values >= t4) and stress.values.max() > t4.max() + 1e3
    eps = back.porosity_field
    assert eps.dims == back.pressure_field.dims and eps.attrs["units"] == "1"
    in_layer = eps.x.values < 37e-3
    # (with the lid, no grain rose above 37 mm; the free surface lets them: the far face
    # of layer_faces follows the grains, and eps above the initial surface is 1 at first)
    assert np.all(eps.values[0, ~in_layer] == 1.0)
    # the gravity pre-stress packs the layer by at most rho_c g L / (rho_p c_s^2) = 5e-6
    assert eps.values[0, in_layer] == pytest.approx(0.4, abs=1e-5)
    assert np.all(eps.values[0, in_layer] < 0.4)
    assert eps.values[:, in_layer].min() < 0.4 - 1e-4
    faces = back.layer_faces
    assert faces.dims == ("time", "face") and faces.attrs["units"] == "m"
    assert list(faces.face.values) == ["near", "far"]
    assert np.all(faces.sel(face="near").values == 0.0)          # the layer stays on the wall
    assert faces.sel(face="far").values[0] == pytest.approx(37e-3, abs=1e-6)
    # grains rose above the initial surface, and the far face with them (by ~16 um)
    assert eps.values[:, ~in_layer].min() < 1.0
    assert faces.sel(face="far").values.max() > 37e-3 + 1e-6
    assert back.attrs["gravity_prestress_Pa"] == pytest.approx(
        0.6 * 7410.0 * 9.81 * 37e-3, rel=0.03)     # rho_c g L, at the first cell centre
