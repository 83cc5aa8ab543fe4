"""Free surfaces on the deformable level: a bed anywhere, both faces free, conservation across
moving faces, the bed's face positions.

A bed thrown across a gap in a closed box (walls both ends, drag and heat
exchange on) keeps gas mass, grain mass, total momentum (the wall impulses
and gravity's counted) and total energy (the grains' potential energy
counted) to round-off while its faces move, its trailing cells drain (the
void merges) and its leading face hits the far wall.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import Skeleton, initial_conserved, run
from shockbed.scene import Model

P0, T0 = 1.0e5, 293.0
RHO0 = P0 / (gas.R_AIR * T0)
RHO_P, CP_S, D = 960.0, 775.0, 1.67e-3     # N2's grains
N, DX, FIRST, N_LAYER = 240, 1e-3, 60, 40


def _thrown(gravity, speed, model=Model(), t_end=8e-3):
    skel = Skeleton(N_LAYER, 0.54, D, RHO_P, CP_S, 200.0, first=FIRST)
    rho, p = np.full(N, RHO0), np.full(N, P0)
    q = initial_conserved(rho, 0.0, p, skel, speed, T0)
    res = run(rho, np.zeros(N), p, DX, t_end, skeleton=skel, solid_v=speed, solid_T=T0,
              gravity=gravity, bc_right="wall", model=model, sample_dt=1e-4)
    return q, res


@pytest.mark.parametrize("gravity, speed", [(0.0, 20.0), (9.81, 20.0), (-9.81, -20.0)])
def test_a_bed_thrown_across_a_gap_conserves_everything_to_round_off(gravity, speed):
    q, res = _thrown(gravity, speed)
    e = res.conserved
    x = (np.arange(N) + 0.5) * DX
    potential = lambda phi: RHO_P * gravity * np.sum(phi * x) * DX
    energy = lambda c: (c[2].sum() + c[5].sum()) * DX + potential(c[3])
    momentum = lambda c: (c[1].sum() + c[4].sum()) * DX
    assert res.steps > 3000
    assert abs(e[0].sum() / q[0].sum() - 1) < 1e-14 and abs(e[3].sum() / q[3].sum() - 1) < 1e-14
    left, right, grid, weight = res.impulse
    assert grid == 0.0
    scale = abs(left) + abs(right)
    assert abs(momentum(e) - momentum(q) - (left - right + weight)) < 1e-14 * scale
    assert abs(momentum(e) - momentum(q)) > 0.1 * abs(momentum(q))     # the walls did act
    if gravity != 0.0:
        assert abs(weight) > 1e-3 * abs(momentum(q))
    assert abs(energy(e) / energy(q) - 1) < 1e-14
    # the faces moved with the grains, and the leading face met a wall
    near, far = res.faces
    assert near[0] == FIRST * DX and far[0] == (FIRST + N_LAYER) * DX
    if speed > 0:
        assert far[-1] == N * DX and near[-1] > near[0] + 0.05
    else:
        # the near face reached the end-wall (the loose bed bouncing off it may leave it
        # again by the last sample: on it from 3.1 to 7.6 ms, 9.5 mm off at 8 ms since
        # grains.face_packing took the harmonic mean, which changed its trailing trace cells)
        assert near.min() == 0.0 and far[-1] < far[0] - 0.03
    assert res.extra["void_merges"] > 0 and np.all(e[3] >= 0.0)


def test_an_offset_bed_without_gravity_stays_exactly_at_rest_and_does_not_spread():
    # strong packing gradients, loose (no stress), gas on both sides: both faces are
    # porosity jumps at rest and free surfaces of grains at rest
    n, first = 200, 70
    k = np.arange(50)
    phi = 0.45 + 0.05 * np.sin(0.4 * k) + 0.03 * (k < 20)
    skel = Skeleton(50, phi, D, RHO_P, CP_S, 200.0, phi0=0.54, first=first)
    res = run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), 1e-3, 2e-3, skeleton=skel,
              solid_T=T0, sample_dt=1e-4)
    assert res.steps > 500
    # round-off only (as on the end-wall, test_deformable): p = (gamma-1) E / eps rounds
    # differently in each cell; what round-off carries across a free face merges back
    assert np.max(np.abs(res.u)) < 1e-10 and np.max(np.abs(res.v)) < 1e-11
    assert np.max(np.abs(res.phi[first:first + 50] - phi)) < 1e-15
    assert np.all(res.phi[:first] == 0.0) and np.all(res.phi[first + 50:] == 0.0)
    # the faces stay where phi crosses half the densest packing next to the empty cells
    near, far = res.faces
    half = 0.5 * phi.max()
    at_near = (first - 0.5 + half / phi[0]) * 1e-3
    at_far = (first + 49.5 + (phi[-1] - half) / phi[-1]) * 1e-3
    assert near == pytest.approx(np.full(near.size, at_near), rel=1e-12)
    assert far == pytest.approx(np.full(far.size, at_far), rel=1e-12)


def test_face_positions_interpolate_where_phi_crosses_half_the_packing():
    # a bed of phi0 = 0.5 with a half-filled cell each side: the faces lie in those cells
    n, first = 60, 20
    phi = np.array([0.125] + [0.5] * 10 + [0.375])
    skel = Skeleton(12, phi, D, RHO_P, CP_S, 200.0, phi0=0.5, first=first)
    res = run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), 1e-3, 1e-5, skeleton=skel,
              solid_T=T0, sample_dt=1e-6, model=Model(drag="none", heat_exchange="none"))
    near, far = res.faces[:, 0]
    # near: between cell 20 (0.125) and cell 21 (0.5); far: between 31 (0.375) and 32 (0)
    assert near == pytest.approx((20.5 + (0.25 - 0.125) / 0.375) * 1e-3, rel=1e-12)
    assert far == pytest.approx((31.5 + (0.375 - 0.25) / 0.375) * 1e-3, rel=1e-12)


def test_grains_outside_the_grid_are_refused_with_the_cells():
    with pytest.raises(ValueError, match=r"skeleton cells 50 .. 59 .* must lie in the grid's "
                                         r"cells 0 .. 54"):
        run(np.full(55, RHO0), np.zeros(55), np.full(55, P0), 1e-3, 1e-4,
            skeleton=Skeleton(10, 0.54, D, RHO_P, CP_S, first=50))
    with pytest.raises(ValueError, match=r"support = 55 must be a face inside the grid"):
        run(np.full(55, RHO0), np.zeros(55), np.full(55, P0), 1e-3, 1e-4,
            skeleton=Skeleton(10, 0.54, D, RHO_P, CP_S), support=55)


def test_a_thin_free_bed_in_a_drag_dominated_flow_accelerates_as_a_body():
    # a 5 mm bed of fine grains (0.2 mm: Darcy time 15 us) off the walls, a pressure drop of
    # 0.2 bar across it, gravity on, no grid: from 0.1 to 0.2 ms the grains' mean velocity
    # grows as (p below - p above) / (mass per area) - g, with p from the run's own field
    # just outside the bed (the gas's momentum in the bed and its rho u^2 make the rest)
    n, dx, first, n_layer, dp, g = 800, 0.25e-3, 400, 20, 2e4, 9.81
    x = (np.arange(n) + 0.5) * dx
    near, far = first * dx, (first + n_layer) * dx
    p = np.where(x < near, P0 + dp, np.where(x > far, P0, P0 + dp * (far - x) / (far - near)))
    rho = p / (gas.R_AIR * T0)
    skel = Skeleton(n_layer, 0.54, 0.2e-3, RHO_P, CP_S, 200.0, first=first)
    args = dict(skeleton=skel, solid_T=T0, gravity=g, bc_right="wall")
    t1, t2, step = 0.1e-3, 0.2e-3, 2e-6
    res = run(rho, np.zeros(n), p, dx, t2, field_stride=1, field_dt=step, sample_dt=step,
              **args)
    speed = []
    for t in (t1, t2):
        s = run(rho, np.zeros(n), p, dx, t, **args).conserved
        speed.append(s[4].sum() / (RHO_P * s[3].sum()))
    mass = RHO_P * skel.phi_array().sum() * dx
    times = res.field_times
    span = (times >= t1 - 1e-12) & (times <= t2 + 1e-12)
    push = res.field[span, first - 1] - res.field[span, first + n_layer]
    force = np.trapezoid(push, times[span]) / (t2 - t1)
    measured = (speed[1] - speed[0]) / (t2 - t1)
    assert measured == pytest.approx(force / mass - g, rel=0.02)
    assert measured > 1e3
    # both faces moved with it (the far one 0.14 mm, the near one 0.10 mm: the drag packs
    # the bed toward its far face)
    moved = res.faces[:, -1] - np.array([near, far])
    assert np.all(moved > 0.3 * dx)


def test_the_dense_to_dilute_closures_are_ergun_below_the_blend_and_continuous():
    from shockbed.numerics import sources as so
    rho, mu, d, w, cp, k_gas = 1.2, 1.8e-5, 0.45e-3, 30.0, 1005.0, 0.026
    log_mu = np.log(mu)
    for eps in (0.39, 0.4, 0.46, 0.6, so.BLEND_START):
        # the same operations: bit-identical to the Ergun path and the paper's heat exchange
        assert so.blended_drag_rates(rho, mu, eps, d, w, so.DRAG_ERGUN, 180.0, 1.8) == \
            so.drag_rates(rho, mu, eps, d, so.DRAG_ERGUN, 180.0, 1.8)
        assert so.blended_heat_conductance(rho, w, log_mu, eps, d, cp, k_gas) == \
            so.heat_conductance(rho, w, log_mu, eps, d, cp, k_gas)
    # continuous at both ends of the blend
    for edge in (so.BLEND_START, so.BLEND_END):
        lo = so.blended_drag_rates(rho, mu, edge - 1e-9, d, w, so.DRAG_ERGUN, 180.0, 1.8)
        hi = so.blended_drag_rates(rho, mu, edge + 1e-9, d, w, so.DRAG_ERGUN, 180.0, 1.8)
        # the rate of du/dt = -(alpha + beta |w|) w
        assert lo[0] + lo[1] * w == pytest.approx(hi[0] + hi[1] * w, rel=1e-6)
        assert so.blended_heat_conductance(rho, w, log_mu, edge - 1e-9, d, cp, k_gas) == \
            pytest.approx(so.blended_heat_conductance(rho, w, log_mu, edge + 1e-9, d, cp, k_gas),
                          rel=1e-6)
    # Wen & Yu beyond: K w / (eps rho) = (3/4) C_d phi |w| w eps^-2.65 / d
    eps = 0.9
    re = eps * rho * w * d / mu
    cd = 24.0 / re * (1.0 + 0.15 * re ** 0.687)
    alpha, beta = so.blended_drag_rates(rho, mu, eps, d, w, so.DRAG_ERGUN, 180.0, 1.8)
    assert beta == 0.0
    assert alpha * w == pytest.approx(0.75 * cd * (1 - eps) * w * w * eps ** -2.65 / d,
                                      rel=1e-12)
    # Gunn at eps = 0.9
    pr = cp * mu / k_gas
    nu = (7 - 10 * eps + 5 * eps ** 2) * (1 + 0.7 * re ** 0.2 * pr ** (1 / 3)) \
        + (1.33 - 2.4 * eps + 1.2 * eps ** 2) * re ** 0.7 * pr ** (1 / 3)
    assert so.blended_heat_conductance(rho, w, log_mu, eps, d, cp, k_gas) == \
        pytest.approx(6 * (1 - eps) / d * nu * k_gas / d, rel=1e-12)


def test_grains_passing_a_free_surface_under_gas_flow_feel_their_own_share_of_the_pressure():
    # N5, 50 mm, c_s = 800 m/s on the study grid: the reflected wave drives gas into the bed
    # (u = -27 m/s in the top cell, a pressure drop of about 3 kPa across the top face), and
    # a trace of grains (phi = 1.2e-8) crosses the free surface at t_hit + 0.2260 ms. The
    # face between the dense top cell and that trace got the mean packing 0.29, so the
    # trace's grains felt 0.29 (p_f - p_i) (-3956 m/s in one grain step) and the next
    # step's Lax-Friedrichs flux threw the top cell's grains across: NaN at 0.2267 ms.
    # With the harmonic mean at the face (at most twice the trace) the trace stays one.
    from shockbed.models import deformable, euler
    from shockbed.scene import Scene
    scene = Scene().with_overrides({"model.skeleton": "deformable",
                                    "model.skeleton_wave_speed": 800, "layer.material": "N5",
                                    "layer.depth_mm": 50.0, "numerics.cells_per_mm": 2.0})
    st = deformable.build(scene)
    tube = st.tube
    res = deformable.run(*tube.state, tube.dx, tube.t_hit + 0.2290e-3, skeleton=st.skeleton,
                         max_sub=64, gravity=st.gravity, support=st.support,
                         tube_width=scene.geometry.tube_width_mm * 1e-3,
                         **euler.run_arguments(tube))
    top = st.skeleton.n_cells - 1
    assert np.all(np.isfinite(res.p)) and np.all(res.p > 0.0)
    # the top cell keeps its packing, the cell above holds at most a trace of grains
    assert res.phi[top] > 0.57 and res.phi[top + 1] < 1e-3
    assert np.max(np.abs(res.v[res.phi > 0.0])) < 10.0
