"""The model levels, one module each, behind one interface.

:mod:`~shockbed.models.euler` (a package: the level, and its solver of any 1D problem)
    The paper's model: 1D Euler equations in the pores of a rigid layer and in
    the gas column, Ergun drag and gas-solid heat exchange (the compiled loop
    of :mod:`shockbed.numerics`).
:mod:`~shockbed.models.filtration`
    The reduced level: the Darcy-Forchheimer pressure equation in the layer,
    implicit in time, coupled to the column by the wave relation of the
    incident state.

Every level module has the same entry points:

``LEVEL``
    The value of ``model.equations`` that selects it.
``READS``
    The scene fields it reads (a section name stands for all its fields);
    the others do not change its result.
``build(scene) -> Setup``
    Grid, initial state, probe stencils and sample grid of a scene.
``solve(setup, progress=None) -> ProbeRun``
    Run it; probe traces on the common sample grid
    (:func:`~shockbed.models.common.first_sample`) and the level's own
    attributes (:class:`~shockbed.models.common.ProbeRun`).

What the levels share (layer grid, probe positions and stencils, sample grid,
:class:`~shockbed.models.common.SimulationError`) is in
:mod:`~shockbed.models.common`. :mod:`shockbed.simulate` keeps the registry of
levels and turns a ProbeRun into the run file's Dataset; a new level is a new
module here and one line there.
"""

from .common import ProbeRun, SimulationError

__all__ = ["ProbeRun", "SimulationError"]
