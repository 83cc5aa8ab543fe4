"""The porosity jump: rest, steady flow, conservation with sources."""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models import euler
from shockbed.numerics.porosity_jump import steady_map, well_balanced_fluxes
from shockbed.scene import Model, Numerics

from helpers.grids import centres

EPS, D = 0.4, 0.45e-3
N, LENGTH = 400, 0.4
N_LAYER = 150


def _porous(eps=EPS, n_layer=N_LAYER):
    return euler.Porous(n_layer, eps, D, (1.0 - eps) * 7410.0 * 449.0)


def _rest_run(interface, t_end=8.0e-3, model=Model()):
    dx, x = centres(N, LENGTH)
    # a contact at rest on the jump too: the layer gas is colder (denser)
    temperature = np.where(np.arange(N) < N_LAYER, 280.0, 320.0)
    p = np.full(N, 1.5e5)
    rho = p / (gas.R_AIR * temperature)
    return euler.run(rho, np.zeros(N), p, dx, t_end, porous=_porous(), solid_T=temperature,
                     model=model, numerics=Numerics(interface=interface),
                     bc_left="wall", bc_right="wall")


def test_rest_is_kept_across_the_jump():
    result = _rest_run("wellbalanced")
    assert result.steps > 3000
    a = np.sqrt(1.4 * 1.5e5 / result.rho.max())
    assert np.max(np.abs(result.u)) < 1e-10 * a
    assert np.max(np.abs(result.p / 1.5e5 - 1.0)) < 1e-12


def test_naive_jump_does_not_keep_rest():
    result = _rest_run("naive")
    a = np.sqrt(1.4 * 1.5e5 / result.rho.max())
    assert np.max(np.abs(result.u)) > 1e-3 * a


@pytest.mark.parametrize("direction", [+1.0, -1.0])
def test_steady_flow_through_the_jump_is_preserved(direction):
    """A steady nozzle solution: phi rho u, H and s continuous across the jump."""
    dx, x = centres(N, LENGTH)
    gas_state = (1.2, direction * 30.0, 1.0e5)            # pure-gas side
    r_l, u_l, p_l = steady_map(*gas_state, 1.0, EPS, 1.4)  # layer side
    layer = np.arange(N) < N_LAYER
    rho = np.where(layer, r_l, gas_state[0])
    u = np.where(layer, u_l, gas_state[1])
    p = np.where(layer, p_l, gas_state[2])
    # flux continuity of the map itself
    h = lambda r, v, pp: 3.5 * pp / r + 0.5 * v * v
    assert abs(EPS * r_l * u_l / (gas_state[0] * gas_state[1]) - 1) < 1e-13
    assert abs(h(r_l, u_l, p_l) / h(*gas_state) - 1) < 1e-13
    assert abs(p_l / r_l ** 1.4 / (gas_state[2] / gas_state[0] ** 1.4) - 1) < 1e-13
    result = euler.run(rho, u, p, dx, 3.0e-3, porous=_porous(), model=Model(drag="none", heat_exchange="none"),
                       bc_left="transmissive", bc_right="transmissive")
    assert result.steps > 1000
    assert np.max(np.abs(result.p / p - 1.0)) < 1e-10
    assert np.max(np.abs(result.u / u - 1.0)) < 1e-9


def test_jump_fluxes_conserve_mass_and_energy_and_handle_choking(air):
    s1, s2 = air["s1"], air["s2"]
    # the incident flow meets gas at rest in the layer: both must share mass and energy flux
    status, fl0, fl1, fl2, fr0, fr1, fr2 = well_balanced_fluxes(
        s1.rho, 0.0, s1.p, EPS, s2.rho, -s2.u, s2.p, 1.0, 1.4)
    assert status in (0, 1)
    assert fl0 == fr0 and fl2 == fr2
    assert fl0 < 0.0                     # gas enters the layer


def test_entry_into_the_layer_chokes_at_large_pressure_ratios():
    """3 bar gas at rest above a layer (eps 0.3) at lower pressure: past the critical
    ratio the mass flux into the layer no longer depends on the layer pressure."""
    def entry(p_layer):
        t = 293.0 * gas.R_AIR
        return well_balanced_fluxes(p_layer / t, 0.0, p_layer, 0.3, 3.0e5 / t, 0.0, 3.0e5, 1.0, 1.4)
    subsonic, weak = entry(0.9e5), entry(0.5e5)
    choked, deeper = entry(0.2e5), entry(0.05e5)
    assert subsonic[0] == 0 and weak[0] == 0
    assert choked[0] == 1 and deeper[0] == 1
    assert abs(subsonic[1]) < abs(weak[1]) < abs(choked[1])
    assert choked[1] == deeper[1]


@pytest.mark.parametrize("energy", ["consistent", "paper"])
def test_closed_tube_conserves_mass_and_total_energy(energy):
    """Walls at both ends, a pressure step driving gas into the layer with drag and heat exchange."""
    dx, x = centres(N, LENGTH)
    p = np.where(x > 0.25, 3.0e5, 1.0e5)
    rho = p / (gas.R_AIR * 293.0)
    porous = _porous()
    result = euler.run(rho, np.zeros(N), p, dx, 3.0e-3, porous=porous, solid_T=293.0,
                       model=Model(energy_source=energy), bc_left="wall", bc_right="wall")
    q0, q1, q2 = result.conserved
    phi = np.where(np.arange(N) < N_LAYER, EPS, 1.0)
    q0_init = phi * rho
    e_init = np.sum(phi * p / 0.4) + np.sum(porous.solid_capacity * 293.0 * (np.arange(N) < N_LAYER))
    e_final = np.sum(q2) + np.sum(porous.solid_capacity * result.solid_T[:N_LAYER])
    assert result.steps > 1000
    assert abs(q0.sum() / q0_init.sum() - 1.0) < 1e-13
    assert abs(e_final / e_init - 1.0) < 1e-13
    # the run did something: gas entered the layer and the solid warmed
    assert q0[:N_LAYER].sum() > 1.2 * q0_init[:N_LAYER].sum()
    assert result.solid_T[:N_LAYER].max() > 293.0 + 1e-3
