"""Sub-cycled grains: the order and Biot tests of tests/test_deformable.py at 1600 m/s.

Above the gas's signal speed the skeleton's sets the step: the loop sub-cycles the
grains inside each gas step with the gas pressure frozen (numerics.skeleton). These
are the linear skeleton wave (speed and observed order) and Biot's fast and slow
standing modes (phase speed and damping against the 4x4 linear dispersion) with a
skeleton of 1600 m/s, each run asserting that it was sub-cycled.
"""

import numpy as np
import pytest

from test_deformable import _biot_rates, _skeleton_wave

C_S = 1600.0


def test_subcycled_linear_skeleton_wave_speed_and_observed_order():
    errors = []
    for cells in (500, 1000, 2000):
        x, res, exact, c, _, base = _skeleton_wave(cells, t_end=0.15e-3, c_s=C_S)
        assert res.substeps >= 4 * res.steps          # sub-cycled: 1600 m/s over the gas's ~350
        dphi = res.phi - base
        errors.append(np.mean(np.abs(dphi - exact)) / np.mean(exact))
        if cells == 2000:
            speed = (np.sum(x * dphi) / np.sum(dphi) - 0.15) / 0.15e-3
            assert speed == pytest.approx(C_S, rel=1e-2)
            assert speed == pytest.approx(c, rel=1e-3)
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert errors[-1] < 2e-3, errors
    assert np.all(order > 1.8), (errors, order)


@pytest.mark.parametrize("mode", ["gas", "skeleton"])
def test_subcycled_biot_waves_with_drag(mode):
    # at 1600 m/s the skeleton-like wave is the fast one
    (speed, damping), (speed_biot, damping_biot), sub = _biot_rates(
        "fast" if mode == "skeleton" else "slow", c_s=C_S)
    assert sub >= 4.0                                  # every run sub-cycled
    assert speed == pytest.approx(speed_biot, rel=2e-2)
    assert damping == pytest.approx(damping_biot, rel=2e-2)
