"""The model levels, one module each, behind one interface.

:mod:`~shockbed.models.euler` (a package: the level, and its solver of any 1D problem)
    The paper's model: 1D Euler equations in the pores of a rigid layer and in
    the gas column, Ergun drag and gas-solid heat exchange (the compiled loop
    of :mod:`shockbed.numerics.stepper`).  Selected by ``model.equations =
    "euler"``.
:mod:`~shockbed.models.filtration`
    The reduced level: the Darcy-Forchheimer pressure equation in the layer,
    implicit in time, coupled to the column by the wave relation of the
    incident state.  Selected by ``model.equations = "filtration"``.
:mod:`~shockbed.models.deformable`
    Beyond the paper: gas in a moving porous skeleton that carries an
    intergranular stress when compressed (the compiled loop of
    :mod:`shockbed.numerics.skeleton`).  Selected by ``model.skeleton =
    "deformable"``.

Every level module has the same entry points:

``LEVEL``
    Its name, the :attr:`~shockbed.scene.Model.level` of the scenes it runs
    (``euler``, ``filtration``, ``deformable``).
``READS``
    The scene fields it reads (a section name stands for all its fields);
    the others do not change its result.
``build(scene) -> Setup``
    Grid, initial state, probe stencils and sample grid of a scene.
``solve(setup, progress=None) -> ProbeRun``
    Run it; probe traces on the common sample grid
    (:func:`~shockbed.models.common.first_sample`) and the level's own
    attributes (:class:`~shockbed.models.common.ProbeRun`).
``run(...)``
    The level's solver below a scene: arrays in, arrays out (the
    verification tests call it directly); ``euler.run`` is
    :func:`shockbed.models.euler.solver.run`.

What the levels share (layer grid, probe positions and stencils, sample grid,
the compiled loops' arguments bound by name,
:class:`~shockbed.models.common.SimulationError`) is in
:mod:`~shockbed.models.common`. :mod:`shockbed.simulate` keeps the registry of
levels and turns a ProbeRun into the run file's Dataset; a new level is a new
module here and one line there.
"""

from .common import ProbeRun, SimulationError

__all__ = ["ProbeRun", "SimulationError"]
