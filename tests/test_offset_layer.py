"""A rigid layer off the end-wall: two porosity jumps, the gap below, probes anywhere.

Offset 0 is the paper's scene, bit for bit the code before the gap existed; with
a gap both faces keep rest and steady flow, a closed tube conserves, and a thin
transparent layer lets the shock through to the end-wall as the normal-shock
relations say.
"""

from pathlib import Path

import numpy as np
import pytest

from shockbed import gas
from shockbed.models import euler
from shockbed.models.euler import Porous
from shockbed.numerics.porosity_jump import steady_map
from shockbed.scene import Model, Scene
from shockbed.simulate import simulate

from helpers import offset_zero_reference
from helpers.grids import centres

EPS, D = 0.4, 0.45e-3
N, LENGTH = 400, 0.4
GAP, N_LAYER = 120, 100          # gas cells 0..119, porous 120..219, gas 220..399
REFERENCE = Path(__file__).parent / "data" / "offset_zero_reference.npz"


def _porous(eps=EPS, n_gap=GAP, n_layer=N_LAYER):
    return Porous(n_layer, eps, D, (1.0 - eps) * 7410.0 * 449.0, n_gap)


def _in_layer(n_gap=GAP, n_layer=N_LAYER, n=N):
    i = np.arange(n)
    return (i >= n_gap) & (i < n_gap + n_layer)


# ------------------------------------------------------------------ offset 0
@pytest.mark.parametrize("key", sorted(offset_zero_reference.SCENES))
def test_offset_zero_is_bit_identical_to_the_code_before_the_gap(key):
    """The paper's layer on the end-wall runs the operations it ran before (commit 02782c0)."""
    ref = np.load(REFERENCE)
    now = offset_zero_reference.traces(key)
    matches = [mode for mode in ("fresh", "cached")
               if all(np.array_equal(now[v], ref[f"{mode}/{key}/{v}"])
                      for v in offset_zero_reference.VARIABLES)]
    assert matches, {v: float(np.max(np.abs(now[v] - ref[f"cached/{key}/{v}"])))
                     for v in offset_zero_reference.VARIABLES}


def test_offset_zero_scene_has_no_gap_and_the_paper_attributes():
    setup = euler.build(Scene.from_dict({"layer": {"material": "N2", "depth_mm": 37.0}}))
    assert setup.n_gap == 0 and setup.porous.n_gap == 0
    assert "layer_offset_mm" not in setup.extra and "cells_gap" not in setup.extra


# ------------------------------------------------------------------ rest and steady flow
@pytest.mark.parametrize("bc_right", ["wall", "transmissive"])
def test_gas_at_rest_stays_exactly_at_rest_across_both_faces(bc_right):
    """A contact at rest on each face (the layer gas colder), drag and heat on: nothing moves."""
    dx, _ = centres(N, LENGTH)
    temperature = np.where(_in_layer(), 280.0, 320.0)
    p = np.full(N, 1.5e5)
    rho = p / (gas.R_AIR * temperature)
    result = euler.run(rho, np.zeros(N), p, dx, 8.0e-3, porous=_porous(), solid_T=temperature,
                       bc_left="wall", bc_right=bc_right)
    assert result.steps > 3000
    assert np.all(result.u == 0.0)
    assert np.all(result.p == 1.5e5)
    assert np.all(result.rho == rho)


def test_the_naive_jump_moves_gas_at_rest_at_both_faces():
    """The control: without the well-balanced solver both faces start a flow."""
    from shockbed.scene import Numerics
    dx, _ = centres(N, LENGTH)
    result = euler.run(np.full(N, 1.2), np.zeros(N), np.full(N, 1e5), dx, 1.0e-3,
                       porous=_porous(), numerics=Numerics(interface="naive"),
                       bc_left="wall", bc_right="wall")
    near, far = GAP, GAP + N_LAYER
    a = np.sqrt(1.4e5 / 1.2)
    for face in (near, far):
        assert np.max(np.abs(result.u[face - 3:face + 3])) > 1e-3 * a


@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_steady_flow_through_both_faces_is_preserved(direction):
    """A steady nozzle solution gas -> layer -> gas: the near face is the mirrored jump."""
    dx, _ = centres(N, LENGTH)
    below = (1.2, direction * 30.0, 1.0e5)
    r_l, u_l, p_l = steady_map(*below, 1.0, EPS, 1.4)
    above = steady_map(r_l, u_l, p_l, EPS, 1.0, 1.4)
    layer = _in_layer()
    top = np.arange(N) >= GAP + N_LAYER
    rho = np.where(layer, r_l, np.where(top, above[0], below[0]))
    u = np.where(layer, u_l, np.where(top, above[1], below[1]))
    p = np.where(layer, p_l, np.where(top, above[2], below[2]))
    assert abs(above[2] / below[2] - 1.0) < 1e-12 and abs(above[1] / below[1] - 1.0) < 1e-12
    result = euler.run(rho, u, p, dx, 3.0e-3, porous=_porous(),
                       model=Model(drag="none", heat_exchange="none"),
                       bc_left="transmissive", bc_right="transmissive")
    assert result.steps > 1000
    assert np.max(np.abs(result.p / p - 1.0)) < 1e-10
    assert np.max(np.abs(result.u / u - 1.0)) < 1e-9


def test_skipping_the_undisturbed_far_gas_stays_exact_with_an_offset_layer(air):
    """A shock coming in from the transmissive end onto a layer after a gap: the loop that
    leaves the undisturbed cells out gives the same bits as the one that updates them all."""
    s1, s2 = air["s1"], air["s2"]
    n = 600
    dx, x = centres(n, 0.6)
    shocked = x > 0.45
    args = (np.where(shocked, s2.rho, s1.rho), np.where(shocked, -s2.u, 0.0),
            np.where(shocked, s2.p, s1.p), dx, 1.5e-3)
    kw = dict(porous=_porous(n_gap=GAP, n_layer=N_LAYER), solid_T=293.0, r_gas=gas.R_AIR,
              probe_cells=[50, 150, 300], probe_weights=[0.5, 0.5, 0.5], sample_dt=1e-5)
    fast = euler.run(*args, **kw)
    full = euler.run(*args, skip_uniform=False, **kw)
    assert fast.steps == full.steps > 500
    for a, b in zip(fast.conserved, full.conserved):
        assert np.array_equal(a, b)
    assert np.array_equal(fast.samples, full.samples)
    # the wave went through the layer (eps 0.4, 0.45 mm grains, 100 mm: a weak one) into the gap
    assert fast.p[:GAP].max() > 1.005 * s1.p


# ------------------------------------------------------------------ conservation
@pytest.mark.parametrize("energy", ["consistent", "paper"])
def test_closed_tube_with_an_offset_layer_conserves_and_stays_mirror_symmetric(energy):
    """Walls at both ends, the layer in the middle, a high pressure on both sides of it.

    Mass and total energy (gas + solid) are conserved to round-off; the set-up is the
    mirror image of itself, so the two faces (one jump seen from each side) must give a
    mirrored flow: u(x) = -u(L - x) and a total momentum of zero, the wall impulses
    equal and opposite.
    """
    n, n_gap, n_layer = 400, 150, 100          # gas 0..149, layer 150..249, gas 250..399
    dx, x = centres(n, LENGTH)
    p = np.where((x < 0.1) | (x > LENGTH - 0.1), 3.0e5, 1.0e5)
    rho = p / (gas.R_AIR * 293.0)
    porous = _porous(n_gap=n_gap, n_layer=n_layer)
    layer = _in_layer(n_gap, n_layer, n)
    result = euler.run(rho, np.zeros(n), p, dx, 3.0e-3, porous=porous, solid_T=293.0,
                       model=Model(energy_source=energy), bc_left="wall", bc_right="wall")
    q0, q1, q2 = result.conserved
    phi = np.where(layer, EPS, 1.0)
    e_init = np.sum(phi * p / 0.4) + porous.solid_capacity * 293.0 * layer.sum()
    e_final = np.sum(q2) + np.sum(porous.solid_capacity * result.solid_T[layer])
    assert result.steps > 1000
    assert abs(q0.sum() / np.sum(phi * rho) - 1.0) < 1e-13
    assert abs(e_final / e_init - 1.0) < 1e-13
    # both faces let gas in: the layer gained mass through each half
    half = n_gap + n_layer // 2
    assert q0[n_gap:half].sum() > 1.2 * EPS * rho[n_gap:half].sum()
    assert q0[half:n_gap + n_layer].sum() > 1.2 * EPS * rho[half:n_gap + n_layer].sum()
    scale = np.max(np.abs(q1))
    assert scale > 1.0
    assert np.max(np.abs(q1 + q1[::-1])) < 1e-10 * scale
    assert abs(q1.sum()) < 1e-10 * scale * n
    assert np.max(np.abs(result.p - result.p[::-1])) < 1e-9 * result.p.max()


# ------------------------------------------------------------------ scenes
def _offset_scene(tube, **extra):
    d = {"ms": 1.3,
         "layer": {"material": "N2", "depth_mm": 20.0},
         "probes": {"G_mm": 150.0, "A_mm": 110.0, "T1_mm": 92.0, "T2_mm": 70.0, "B_mm": 30.0,
                    "T4_mm": 0.0},
         "geometry": {"layer_offset_mm": 80.0, "tube": tube, "column_mm": 400.0,
                      "channel_mm": 600.0, "driver_mm": 400.0},
         "numerics": {"cells_per_mm": 2.0},
         "output": {"t_end_ms": 1.5}}
    for key, value in extra.items():
        d.setdefault(key, {}).update(value)
    return Scene.from_dict(d)


@pytest.mark.parametrize("tube", ["column", "shock_tube"])
def test_a_shock_runs_through_an_offset_layer_with_probes_everywhere(tube):
    """Probes above (G, A), in the layer (T1), in the gap (B) and on the end-wall (T4)."""
    scene = _offset_scene(tube)
    setup = euler.build(scene)
    assert setup.n_gap == 160 and setup.n_layer == 40          # 80 mm and 20 mm at 0.5 mm
    names, cells, weights, xs, left_out = setup.probes
    assert left_out == ["T2"]                                   # 70 mm: in the gap
    ds = simulate(scene)
    assert ds.attrs["layer_offset_mm"] == 80.0 and ds.attrs["cells_gap"] == 160
    # every stencil in one region of constant porosity
    region = np.where(np.arange(setup.n) < 160, 0, np.where(np.arange(setup.n) < 200, 1, 2))
    for c, w in zip(cells, weights):
        assert w == 0.0 or region[c] == region[c + 1]
    state2 = gas.normal_shock(1.3, scene.ambient.p1, scene.ambient.T1)
    w = 1.3 * float(gas.sound_speed(scene.ambient.T1))
    t = ds.time.values
    p1 = scene.ambient.p1
    arrival = {}
    for probe in ("G", "A", "T1", "B", "T4"):
        p = ds.pressure.sel(probe=probe).values
        rise = np.flatnonzero(p > p1 + 0.5 * (state2.p - p1))
        assert rise.size, probe
        arrival[probe] = t[rise[0]]
    # t = 0 when the ideal incident shock reaches the far face (100 mm)
    for probe, x_mm in (("G", 150.0), ("A", 110.0)):
        assert abs(arrival[probe] + (x_mm - 100.0) * 1e-3 / w) < 8e-6, (probe, arrival)
    assert arrival["A"] < arrival["T1"] < arrival["B"] < arrival["T4"]


def test_a_transparent_layer_lets_the_shock_reflect_at_the_end_wall_as_the_relations_say():
    """eps 0.999, no drag, no heat exchange: the layer is all but absent.

    The incident shock crosses it, reaches the end-wall at (offset + depth) / W after
    t = 0 and reflects: the end-wall probe reads p5 of the ideal reflection within 0.5 %,
    and the gap probe p2 behind the transmitted shock.
    """
    scene = Scene.from_dict({
        "ms": 1.3,
        "layer": {"material": "custom", "depth_mm": 4.0, "d_mm": 1.0, "eps": 0.999,
                  "rho_p_g_cm3": 2.5, "solid_cp": 840.0},
        "probes": {"G_mm": 150.0, "B_mm": 40.0, "E_mm": 0.0},
        "geometry": {"layer_offset_mm": 80.0, "column_mm": 400.0},
        "model": {"drag": "none", "heat_exchange": "none"},
        "numerics": {"cells_per_mm": 4.0}, "output": {"t_end_ms": 0.6}})
    ds = simulate(scene)
    amb = scene.ambient
    state2 = gas.normal_shock(1.3, amb.p1, amb.T1)
    state5, _, _ = gas.reflected_shock(1.3, amb.p1, amb.T1)
    w = 1.3 * float(gas.sound_speed(amb.T1))
    t = ds.time.values
    p_wall = ds.pressure.sel(probe="E").values
    hit = t[np.flatnonzero(p_wall > amb.p1 + 0.5 * (state5.p - amb.p1))[0]]
    assert abs(hit - 84e-3 / w) < 6e-6
    after = (t > hit + 50e-6) & (t < hit + 150e-6)
    assert abs(np.median(p_wall[after]) / state5.p - 1.0) < 0.005
    # the gap probe: p2 behind the transmitted shock before the reflection comes back
    p_gap = ds.pressure.sel(probe="B").values
    between = (t > 44e-3 / w + 30e-6) & (t < hit)
    assert between.sum() > 10
    assert abs(np.median(p_gap[between]) / state2.p - 1.0) < 0.005


def test_a_layer_that_reaches_the_last_cell_after_a_gap_is_refused():
    with pytest.raises(ValueError, match="porous.n_gap"):
        euler.run(np.ones(10), np.zeros(10), np.ones(10), 0.1, 0.1,
                  porous=Porous(5, 0.4, 1e-3, 1e6, n_gap=5))


def test_the_filtration_level_refuses_an_offset_layer():
    with pytest.raises(ValueError, match=r"geometry.layer_offset_mm = 30.0: model.equations = "
                                         r"'filtration' computes a layer on the end-wall only"):
        Scene.from_dict({"layer": {"material": "N2", "depth_mm": 37.0},
                         "geometry": {"layer_offset_mm": 30.0},
                         "model": {"equations": "filtration"}})
    with pytest.raises(ValueError, match="filtration"):
        Scene().with_overrides({"model.equations": "filtration",
                                "geometry.layer_offset_mm": 10.0})
