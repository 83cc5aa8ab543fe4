"""T5, the sampled end-wall stress, against the wall force the momentum balance uses.

A deformable run samples T5 (``wall_stress``) as the wall cell's p + sigma, while the
wall impulse (``impulse_end_wall_N_s_m2``, the mixture momentum balance) integrates
the wall face's flux: the gas's wall-face momentum flux plus the grains'. They are
two quantities. Tested from the outside (the kernel is not changed here):

- at rest under gravity their difference is exactly the weight of half the wall cell
  (the cell centre carries the grains above it, the wall all of them);
- in a scene (N2, 37 mm, 200 m/s, the production grid) the wall force averaged over
  50 us windows (impulse differences of runs stopped at the window ends) and T5
  averaged over the same windows agree to 0.5 % of p5 - p1 at the fronts and to
  0.01 % on the first maximum's plateau; the gap at the fronts does not shrink with
  the grid (1, 2, 4 cells/mm: 1.0, 0.69, 0.63 kPa at most), so it is not the O(dx)
  half-cell inertia alone: it is the wall face's Riemann (star) state, which differs
  from the wall cell's while a front reflects there. Making them one quantity needs
  a kernel change: sample the wall face's flux (the loop's ``wall0 + sums[0]``, what
  the impulse integrates) in ``_wall_values`` instead of the wall cell's p + sigma.
"""

import numpy as np
import pytest

from shockbed import gas
from shockbed.models import deformable, euler
from shockbed.models.deformable import Skeleton, hydrostatic_packing, run
from shockbed.scene import Scene

P0, T0 = 1.0e5, 293.0
RHO0 = P0 / (gas.R_AIR * T0)
G = 9.81


def test_at_rest_the_wall_force_exceeds_t5_by_half_the_wall_cells_weight():
    rho_p, phi0, c_s, dx, nl, n = 7410.0, 0.6, 200.0, 0.5e-3, 100, 160   # N4's grains
    phi = hydrostatic_packing(nl, phi0, rho_p, c_s, G, dx)
    skel = Skeleton(nl, phi, 0.45e-3, rho_p, 449.0, c_s, phi0=phi0)
    t_end = 1e-3
    res = run(np.full(n, RHO0), np.zeros(n), np.full(n, P0), dx, t_end, skeleton=skel,
              solid_T=T0, gravity=G, bc_right="wall", sample_dt=1e-5)
    wall_force = res.impulse[0] / t_end
    t5 = res.wall[0]
    assert np.ptp(t5) < 1e-9 * P0                      # at rest: T5 constant
    half_cell = 0.5 * rho_p * phi[0] * G * dx           # 1.09 Pa
    assert wall_force - t5.mean() == pytest.approx(half_cell, rel=1e-6)
    # and the wall carries the whole bed: the gas pressure plus all the weight
    assert wall_force == pytest.approx(P0 + rho_p * G * dx * phi.sum(), rel=1e-12)


def _window_means(cells_per_mm, windows=16, width=50e-6):
    """(wall force, T5) averaged over consecutive windows from the shock's arrival on."""
    scene = Scene().with_overrides({"layer.material": "N2", "layer.depth_mm": 37.0,
                                    "numerics.cells_per_mm": cells_per_mm,
                                    "model.skeleton": "deformable",
                                    "model.skeleton_wave_speed": 200.0,
                                    "geometry.gravity_m_s2": 0.0})
    setup = deformable.build(scene)
    tube = setup.tube
    kw = {**euler.run_arguments(tube), "sample_t0": 0.0, "sample_dt": 0.5e-6}
    ends = tube.t_hit + np.arange(windows + 1) * width
    impulse = []
    for t_end in ends:
        res = run(*tube.state, tube.dx, t_end, skeleton=setup.skeleton, max_sub=64,
                  gravity=setup.gravity, support=setup.support, **kw)
        impulse.append(res.impulse[0])
    ts, t5 = res.sample_times, res.wall[0]
    out = []
    for a, b, ia, ib in zip(ends[:-1], ends[1:], impulse[:-1], impulse[1:]):
        sel = (ts >= a - 1e-12) & (ts <= b + 1e-12)
        mean = np.trapezoid(t5[sel], ts[sel]) / (ts[sel][-1] - ts[sel][0])
        out.append(((ib - ia) / (b - a), mean))
    p1 = float(tube.state[2][-1])
    return np.array(out), p1


def test_sampled_t5_and_the_wall_force_agree_in_a_scene():
    means, p1 = _window_means(2.0)
    force, t5 = means.T
    scale = np.max(force) - p1                   # about p5 - p1 on the plateau
    gap = np.abs(force - t5) / scale
    assert gap.max() < 5e-3, gap                 # measured 2.5e-3 (0.69 kPa), at the fronts
    # on the first maximum's plateau (the windows where both are within 2 % of the top:
    # the window of the onset, 2.4e-4, is a front's)
    plateau = (force - p1 > 0.98 * scale) & (t5 - p1 > 0.98 * scale)
    assert plateau.sum() >= 2
    assert gap[plateau].max() < 1e-4, gap[plateau]     # measured 0.8e-5 to 1.9e-5
    # the two first maxima of the window means agree as closely
    assert abs(force.max() - t5.max()) < 2e-4 * scale
