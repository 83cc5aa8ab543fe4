"""The compaction heat H_c >= 0 (the second law) where the grains' scheme guarantees it.

H_c is the grains' mechanical energy the scheme dissipates in a cell and grain step
(:func:`shockbed.numerics.grains.grain_update`, the run's ``compaction_heat_*``).  A
first-order local Lax-Friedrichs (Rusanov) flux satisfies a cell entropy inequality for
the convex mechanical energy rho_p phi (v^2/2 + e_s(phi)) (Tadmor 1984) when its speed
bounds the waves of the face's Riemann fan: in a box of compressed grains alone (no gas
force, walls at both ends) H_c >= 0 holds in every cell and step to round-off.  A loose
packing has no wave of its own, so the flux's speed there is |v| alone and colliding
loose grains (whose fan holds a compressed state) can break it.  What else breaks it is documented in docs/deformable.md ("The compaction heat
H_c and the second law"): the second-order (MUSCL-Hancock) face states, and the
gas-pressure force's work, evaluated with the step's mean velocity while the same update
also moves grains between cells.  So the assertion is made where it holds, and the
others are measured (the run file's diagnostic), not asserted.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models.deformable import Skeleton, run
from shockbed.scene import Model, Numerics

N, DX = 200, 1.0e-3


def _box(order: int, c_s: float, grain_flux: str = "lax_friedrichs"):
    """A compression pulse in a box filled with grains, gas at 1 Pa: no gas force to speak of."""
    x = (np.arange(N) + 0.5) * DX
    phi = 0.56 + 0.01 * np.exp(-((x - 0.1) / 0.01) ** 2)
    p = np.full(N, 1.0)
    rho = p / (gas.R_AIR * 293.0)
    return run(rho, np.zeros(N), p, DX, 1e-3,
               skeleton=Skeleton(N, phi, 1e-3, 2500.0, 800.0, c_s, phi0=0.55),
               model=Model(drag="none", heat_exchange="none"),
               numerics=Numerics(order=order, grain_flux=grain_flux),
               bc_right="wall")


@pytest.mark.parametrize("grain_flux", ["lax_friedrichs", "continuous"])
@pytest.mark.parametrize("c_s", [200.0, 1600.0])
def test_first_order_grains_never_produce_negative_compaction_heat(c_s, grain_flux):
    # numerics.grain_flux = 'continuous': its energy dissipation is w . D
    # (grain_flux._lf_continuous), whose face total D0 [dE_el/dphi] + rho_p phi s [v]^2 / 2
    # is >= 0
    res = _box(1, c_s, grain_flux)
    x = res.extra
    assert x["compaction_heat"] > 0.0                     # the pulse steepens and dissipates
    assert x["compaction_heat_negative"] == 0             # no cell-step below -1e-12 relative
    assert x["compaction_heat_min_relative"] > -1e-12


def test_second_order_states_are_measured_not_assumed():
    # the same box at second order: the diagnostic exists and its negative part is smaller
    # than the positive total (an estimate, not a law)
    x = _box(2, 200.0).extra
    assert x["compaction_heat"] > 0.0
    assert x["compaction_heat_negative_sum"] <= 0.0
    assert abs(x["compaction_heat_negative_sum"]) < x["compaction_heat"]


def _trace_above_bed(order: int, grain_flux: str, v_trace: float):
    """An unstressed bed (phi0) with a trace of grains (phi = 0.01) moving in the cell above it."""
    n_bed = 101
    phi = np.full(n_bed, 0.55)
    phi[-1] = 0.01
    v = np.zeros(n_bed)
    v[-1] = v_trace
    p = np.full(N, 1.0)
    return run(p / (gas.R_AIR * 293.0), np.zeros(N), p, DX, 1e-3,
               skeleton=Skeleton(n_bed, phi, 1e-3, 2500.0, 800.0, 200.0, phi0=0.55),
               solid_v=v, model=Model(drag="none", heat_exchange="none"),
               numerics=Numerics(order=order, grain_flux=grain_flux), bc_right="wall")


@pytest.mark.parametrize("v_trace", [-5.0, 5.0])
@pytest.mark.parametrize("order", [1, 2])
def test_a_trace_of_grains_beside_the_bed_gains_no_energy_with_the_continuous_flux(order,
                                                                                 v_trace):
    # grain_flux._lf_continuous diffuses the velocity at the looser packing: at the mean
    # packing the trace took 28 times its share of the face's momentum in one step and the
    # negative compaction heat was -395 J/m2 (against a total of 0.31); measured now
    # -1e-9 (first order) and -3.5e-5 (second) of 0.31, Lax-Friedrichs' -2.6e-6 and -2.4e-9
    x = _trace_above_bed(order, "continuous", v_trace).extra
    assert x["compaction_heat"] > 0.0
    assert abs(x["compaction_heat_negative_sum"]) < 1e-3 * x["compaction_heat"]
