"""The wrappers call the compiled loops by name, and both levels share one sample grid."""

import inspect

import numpy as np
import pytest
from numba import njit

from shockbed.models import common, deformable, filtration
from shockbed.models.euler import solver
from shockbed.numerics import skeleton, stepper

N = 40
DX = 1e-3


@njit
def _toy(a, b, t_stop):
    return a + b + t_stop


class _Disagreeing:
    """A stand-in kernel whose signature is a real one's with one name changed or added."""

    def __init__(self, kernel, rename=None, add=None):
        params = list(inspect.signature(kernel.py_func).parameters.values())
        if rename:
            params = [p.replace(name=rename[1]) if p.name == rename[0] else p for p in params]
        if add:
            params.append(inspect.Parameter(add, inspect.Parameter.POSITIONAL_OR_KEYWORD))

        def py_func(*args):
            raise AssertionError("a kernel that disagrees with its wrapper must not run")

        py_func.__signature__ = inspect.Signature(params)
        py_func.__name__ = kernel.py_func.__name__
        py_func.__module__ = kernel.py_func.__module__
        self.py_func = py_func
        self.signatures = []

    def __call__(self, *args):
        raise AssertionError("a kernel that disagrees with its wrapper must not run")


def _gas():
    x = (np.arange(N) + 0.5) * DX
    high = x > 0.6 * N * DX
    return np.full(N, 1.2), np.zeros(N), np.where(high, 2e5, 1e5)


def _run_euler(**kw):
    rho, u, p = _gas()
    porous = solver.Porous(10, 0.4, 1e-3, 0.6 * 2500.0 * 800.0)
    return solver.run(rho, u, p, DX, 2e-5, porous=porous, solid_T=293.0, **kw)


def _run_deformable(**kw):
    rho, u, p = _gas()
    grains = deformable.Skeleton(10, 0.6, 1e-3, 2500.0, 800.0, 200.0)
    return deformable.run(rho, u, p, DX, 2e-5, skeleton=grains, solid_T=293.0, **kw)


def _run_filtration():
    return filtration.run(np.full(N, 1e5), DX, 2e-5, 5e-6, eps=0.4, d=1e-3,
                          drive=([0.0, 1.0], [2e5, 2e5]))


PROBES = dict(probe_cells=[5, 30], probe_weights=[0.5, 0.25], sample_t0=2e-6, sample_dt=3e-6)
FIELD = dict(field_stride=3, field_t0=1e-6, field_dt=4e-6, field_cells=30)


def test_arguments_are_bound_by_name_in_the_kernels_order():
    assert common.kernel_args(_toy, {"t_stop": 3.0, "a": 1.0, "b": 2.0}) == (1.0, 2.0, 3.0)


def test_binding_names_the_missing_and_the_unexpected_arguments():
    with pytest.raises(TypeError, match=r"missing \['b'\], unexpected \['c'\]"):
        common.kernel_args(_toy, {"a": 1.0, "c": 2.0, "t_stop": 3.0})
    with pytest.raises(TypeError, match=r"missing \[\], unexpected \['d'\]"):
        common.kernel_args(_toy, {"a": 1.0, "b": 2.0, "t_stop": 3.0, "d": 4.0})


@pytest.mark.parametrize("module,kernel,run", [
    (solver, stepper.advance, _run_euler),
    (deformable, skeleton.advance, _run_deformable),
])
def test_each_wrapper_names_every_parameter_of_its_loop(monkeypatch, module, kernel, run):
    seen = []
    real = common.run_loop

    def spy(loop, named):
        seen.append((loop, set(named)))
        return real(loop, named)

    monkeypatch.setattr(module, "run_loop", spy)
    run(**PROBES)
    assert seen == [(kernel, set(inspect.signature(kernel.py_func).parameters))]


def test_the_filtration_wrapper_names_every_parameter_of_its_loop(monkeypatch):
    seen = []
    real = common.kernel_args

    def spy(kernel, named):
        seen.append((kernel, set(named)))
        return real(kernel, named)

    monkeypatch.setattr(filtration, "kernel_args", spy)
    _run_filtration()
    params = set(inspect.signature(filtration.advance.py_func).parameters)
    assert seen == [(filtration.advance, params)]


@pytest.mark.parametrize("change,missing,unexpected", [
    ({"rename": ("dx", "cell_size")}, "cell_size", "'dx'"),
    ({"add": "gravity"}, "gravity", ""),
])
@pytest.mark.parametrize("module,run", [
    (stepper, _run_euler), (skeleton, _run_deformable), (filtration, _run_filtration),
])
def test_a_loop_that_disagrees_with_its_wrapper_fails(monkeypatch, change, missing, unexpected,
                                                      module, run):
    monkeypatch.setattr(module, "advance", _Disagreeing(module.advance, **change))
    with pytest.raises(TypeError, match=rf"missing \['{missing}'\], unexpected \[{unexpected}\]"):
        run()


def test_both_levels_sample_on_one_grid():
    rigid = _run_euler(**PROBES, **FIELD)
    grains = _run_deformable(**PROBES, **FIELD)
    assert rigid.sample_times.size > 1 and rigid.field_times.size > 1
    assert np.array_equal(rigid.sample_times, grains.sample_times)
    assert np.array_equal(rigid.field_times, grains.field_times)
    assert np.array_equal(rigid.field_x, grains.field_x)
    assert rigid.samples.shape == grains.samples.shape == (2, 3, rigid.sample_times.size)
    assert grains.field.shape == grains.field_eps.shape == rigid.field.shape
    assert rigid.field.shape == (rigid.field_times.size, rigid.field_x.size)


def test_only_the_deformable_level_samples_without_probes():
    # the rigid loop records probes only; the deformable one also the end-wall values
    grid = {k: v for k, v in PROBES.items() if k.startswith("sample")}
    rigid = _run_euler(**grid)
    grains = _run_deformable(**grid)
    assert rigid.sample_times.size == 0 and rigid.samples.shape == (0, 3, 0)
    assert grains.sample_times.size > 1 and grains.samples.shape == (0, 3, grains.wall.shape[1])
    assert np.array_equal(grains.sample_times, _run_euler(**PROBES).sample_times)


def test_the_sample_grid_counts_the_point_at_the_end():
    assert common.grid_count(0.0, 1.0, 0.1) == 11
    assert common.grid_count(0.0, 1.0 - 1e-13, 0.1) == 11
    assert common.grid_count(0.0, 0.95, 0.1) == 10
    grid = common.sample_grid(N, 1.0, sample_t0=0.5, sample_dt=0.1)
    assert grid.n_samples == 6 and grid.n_field_t == 0 and grid.field_array().shape == (0, 0)
    off = common.sample_grid(N, 1.0)
    assert off.n_samples == 0 and off.sample_times().size == 0
    assert common.sample_grid(N, 1.0, sample_t0=2.0, sample_dt=0.1).n_samples == 0
