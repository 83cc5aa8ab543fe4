"""Gravity on the deformable level: the pre-stress of a bed at rest and its discrete equilibrium.

A bed at rest under gravity on the end-wall or on a grid (near face, and far
face with negative gravity), loose or dense, stays at rest to round-off for
thousands of steps, gas and grains.  The bound: the stress is known from the
packing only to rho_p c_s^2 ulp(phi) (3e-8 Pa for N4's iron at 200 m/s), so
the residual force per volume is of order that over dx and the drift of the
grains after t is v_ulp = rho_p c_s^2 ulp(phi) t / (dx rho_p phi); the tests
allow 20 v_ulp (1e-9 m/s here).  Without the hydrostatic state (a uniform
packing under the same gravity) the bed settles at 1e-2 m/s: the bound can
fail.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models import deformable
from shockbed.models.deformable import Skeleton, hydrostatic_packing, run
from shockbed.numerics import skeleton as sk
from shockbed.scene import Scene

P0, T0 = 1.0e5, 293.0
RHO0 = P0 / (gas.R_AIR * T0)
G = 9.81
N4 = dict(rho_p=7410.0, d=0.45e-3, cp=449.0, phi0=0.6)
N2 = dict(rho_p=960.0, d=1.67e-3, cp=775.0, phi0=0.54)


def _rest(grains, n, first, n_layer, gravity, support, phi0=None, phi_max=0.64, c_s=200.0,
          dx=0.5e-3, t_end=5e-3, packing=None):
    phi0 = grains["phi0"] if phi0 is None else phi0
    phi = (hydrostatic_packing(n_layer, phi0, grains["rho_p"], c_s, gravity, dx, phi_max)
           if packing is None else np.full(n_layer, packing))
    skel = Skeleton(n_layer, phi, grains["d"], grains["rho_p"], grains["cp"], c_s, phi0=phi0,
                    phi_max=phi_max, first=first)
    res = run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), dx, t_end, skeleton=skel,
              solid_T=T0, gravity=gravity, support=support, bc_right="wall")
    # the drift one ulp of the packing's stress gives in t_end (module notes)
    modulus = grains["rho_p"] * c_s ** 2
    v_ulp = modulus * np.spacing(phi_max) * t_end / (dx * grains["rho_p"] * phi0)
    return res, phi, v_ulp


def _assert_at_rest(res, phi, first, n_layer, v_ulp):
    bed = slice(first, first + n_layer)
    assert res.steps > 2000
    assert np.max(np.abs(res.v)) < 20 * v_ulp
    assert np.max(np.abs(res.phi[bed] - phi)) < 1e-11
    assert np.all(np.delete(res.phi, np.arange(first, first + n_layer)) == 0.0)
    assert np.max(np.abs(res.u)) < 1e-10
    assert np.max(np.abs(res.p / P0 - 1.0)) < 1e-12


def test_hydrostatic_packing_carries_the_weight_from_zero_at_the_free_face():
    dx, n_layer, c_s = 0.5e-3, 276, 200.0                     # N4, 138 mm, 2 cells/mm
    phi = hydrostatic_packing(n_layer, 0.6, N4["rho_p"], c_s, G, dx)
    modulus = N4["rho_p"] * c_s ** 2
    sigma = np.array([sk.stress(f, 0.6, 0.64, modulus) for f in phi])
    weight = np.cumsum((N4["rho_p"] * G * dx * phi)[::-1])[::-1]   # grains above each face
    centre = np.append(0.5 * (weight[:-1] + weight[1:]), 0.5 * weight[-1])
    assert sigma == pytest.approx(centre, rel=1e-9)
    assert np.all(np.diff(sigma) < 0.0) and sigma[-1] < 0.01 * sigma[0]
    # rho_c g L at the end-wall: 6.0 kPa for N4 at 138 mm (rho_c = rho_p phi0 = 4446 kg/m3;
    # Table 1's 4460 gives 6.04 kPa); the pre-stress packs the bed by 2e-5 relatively
    assert weight[0] == pytest.approx(7410.0 * 0.6 * G * 0.138, rel=3e-5)
    assert round(weight[0] / 1e3, 1) == 6.0
    # negative gravity: the same profile mirrored (free face nearest the end-wall)
    up = hydrostatic_packing(n_layer, 0.6, N4["rho_p"], c_s, -G, dx)
    assert up[::-1] == pytest.approx(phi, abs=1e-15)


def test_paper_n4_138mm_on_the_end_wall_stays_at_rest_under_gravity():
    res, phi, v_ulp = _rest(N4, 400, 0, 276, G, None)
    _assert_at_rest(res, phi, 0, 276, v_ulp)
    left, right, grid, weight = res.impulse
    # the end-wall carries the weight: its impulse is the gas's plus the grains' weight
    bed_weight = N4["rho_p"] * G * 0.5e-3 * phi.sum()
    t_end = 5e-3
    assert weight == pytest.approx(-bed_weight * t_end, rel=1e-12)
    assert left - right == pytest.approx(bed_weight * t_end, rel=1e-9)
    assert grid == 0.0


@pytest.mark.parametrize("gravity, support", [(G, 100), (-G, 200)])
def test_an_offset_bed_on_a_grid_stays_at_rest(gravity, support):
    # cells 100..199 of 400: the grid at the near face (gravity toward the end-wall) or at
    # the far face (negative gravity, the end-wall on top); gas on both sides
    res, phi, v_ulp = _rest(N4, 400, 100, 100, gravity, support)
    _assert_at_rest(res, phi, 100, 100, v_ulp)
    left, right, grid, weight = res.impulse
    # (the two time integrals round differently over 4000 steps)
    assert grid == pytest.approx(-weight, rel=1e-10) and abs(grid) > 0.0
    assert left == pytest.approx(right, rel=1e-13)      # the gas alone at both ends


def test_a_dense_packing_near_phi_max_stays_at_rest():
    res, phi, v_ulp = _rest(N4, 400, 0, 276, G, None, phi0=0.63, phi_max=0.64)
    _assert_at_rest(res, phi, 0, 276, v_ulp)


def test_light_grains_stay_at_rest_and_a_uniform_packing_does_not():
    res, phi, v_ulp = _rest(N2, 400, 0, 276, G, None)
    _assert_at_rest(res, phi, 0, 276, v_ulp)
    # the same bed without its pre-stress settles under its weight: the test can fail
    res, _, _ = _rest(N2, 400, 0, 276, G, None, packing=0.54, t_end=2e-3)
    assert np.max(np.abs(res.v)) > 1e-3


def test_a_scene_builds_its_bed_at_rest_on_what_holds_it():
    base = {"layer.material": "N4", "layer.depth_mm": 138.0, "numerics.cells_per_mm": 2.0,
            "model.skeleton": "deformable"}
    setup = deformable.build(Scene().with_overrides(base))
    skel = setup.skeleton
    assert setup.gravity == G and setup.support is None and skel.first == 0
    assert skel.reference == pytest.approx(0.6) and skel.phi_max == 0.64
    modulus = skel.rho_p * skel.wave_speed ** 2
    bottom = sk.stress(skel.phi_array()[0], skel.reference, skel.phi_max, modulus)
    assert bottom == pytest.approx(7410.0 * 0.6 * G * (0.138 - 0.25e-3), rel=1e-4)
    # no gravity: no pre-stress, nothing holds the bed but the end-wall
    flat = deformable.build(Scene().with_overrides({**base, "geometry.gravity_m_s2": 0.0}))
    assert np.all(flat.skeleton.phi_array() == skel.reference) and flat.support is None
    # a denser law limit reaches the kernel
    dense = deformable.build(Scene().with_overrides({**base, "model.skeleton_phi_max": 0.66}))
    assert dense.skeleton.phi_max == 0.66


def test_build_places_the_bed_after_the_gap_and_its_grid_where_the_scene_says(monkeypatch):
    import dataclasses

    base = {"layer.material": "N4", "layer.depth_mm": 37.0, "numerics.cells_per_mm": 2.0,
            "model.skeleton": "deformable"}
    # negative gravity on the end-wall: the grid at the far face holds the bed, whose stress
    # vanishes at the near face (the end-wall is on top)
    hung = deformable.build(Scene().with_overrides({**base, "geometry.gravity_m_s2": -G}))
    n_layer = hung.tube.n_layer
    assert hung.support == n_layer and hung.gravity == -G
    phi = hung.skeleton.phi_array()
    assert phi[0] < phi[-1] and np.all(np.diff(phi) > 0.0)
    # an offset tube (the rigid level's euler.Setup.n_gap): grains at n_gap .. n_gap + n_layer - 1
    real = deformable.euler.build
    monkeypatch.setattr(deformable.euler, "build",
                        lambda scene: dataclasses.replace(real(scene), n_gap=40))
    offset = deformable.build(Scene().with_overrides({**base, "geometry.gravity_m_s2": -G}))
    assert offset.skeleton.first == 40 and offset.support == 40 + n_layer
    assert offset.skeleton.cells == slice(40, 40 + n_layer)
