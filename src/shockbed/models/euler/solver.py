"""Run the compiled kernel on any 1D problem: arrays in, arrays out.

This is the layer between the numerical kernels (plain arrays, integer codes)
and the scenes of the paper (:mod:`shockbed.models.euler`).  Verification
tests use it directly for Sod, closed tubes, rest states and the Darcy limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ... import gas
from ...numerics import stepper
from ...numerics.finite_volume import (BC_CODES, STATUS_JUMP_UNSUPPORTED, STATUS_MAX_STEPS,
                                       STATUS_NONPHYSICAL)
from ...numerics.fluxes import FLUX_CODES
from ...numerics.porosity_jump import INTERFACE_CODES
from ...numerics.reconstruction import LIMITER_CODES
from ...numerics.sources import DRAG_CODES, ENERGY_CODES, HEAT_CODES, NUSSELT_CODES, SOURCE_CODES
from ...numerics.stepper import TIME_CODES
from ...scene import Model, Numerics
from ..common import SimulationError, run_loop, sample_grid


@dataclass(frozen=True)
class Porous:
    """The porous cells: next to the left boundary, or after a gap of gas.

    Parameters
    ----------
    n_cells : int
        Number of porous cells (cells n_gap .. n_gap+n_cells-1).
    eps : float
        Porosity.
    d : float
        Particle diameter in m.
    solid_capacity : float
        Solid heat capacity per mixture volume, (1 - eps) rho_p solid_cp, J/(m^3 K)
        (solid_cp the solid's specific heat).
    n_gap : int
        Gas cells between the left boundary and the layer (0, the default: the
        layer on the wall, the paper's scene).
    """

    n_cells: int
    eps: float
    d: float
    solid_capacity: float
    n_gap: int = 0


@dataclass
class RunResult:
    """Final state, probe samples and cost of one run."""

    rho: np.ndarray
    u: np.ndarray
    p: np.ndarray
    solid_T: np.ndarray
    conserved: tuple
    samples: np.ndarray            # (n_probes, 3, n_samples): p, T, u
    sample_times: np.ndarray       # in the problem's clock
    field: np.ndarray              # (n_field_times, n_field_x) pressure
    field_times: np.ndarray
    field_x: np.ndarray
    steps: int
    wall_time_s: float
    chokes: int
    compile_s: float = 0.0         # compilation or cache loading before the timed run
    extra: dict = field(default_factory=dict)

    @property
    def cell_updates_per_s(self) -> float:
        """Throughput of the compiled loop."""
        return self.rho.size * self.steps / max(self.wall_time_s, 1e-12)


def run(rho, u, p, dx, t_end, *, porous: Porous | None = None, solid_T=None,
        model: Model = Model(), numerics: Numerics = Numerics(),
        bc_left="wall", bc_right="transmissive", reservoir=(1.0, 1.0),
        probe_cells=(), probe_weights=(), sample_t0=0.0, sample_dt=None,
        field_stride=0, field_t0=0.0, field_dt=None, field_cells=None, max_steps=10_000_000,
        gamma=gas.GAMMA, r_gas=gas.R_AIR, skip_uniform=True, transport=gas.AIR):
    """Advance a 1D state to ``t_end`` with the compiled loop.

    Parameters
    ----------
    rho, u, p : array_like
        Initial primitive state per cell (interstitial velocity in the layer).
    dx : float
        Cell size.
    t_end : float
        End time (the run starts at 0).
    porous : Porous, optional
        The porous cells (at the left end, or after ``porous.n_gap`` gas
        cells; then the layer must end before the last cell); None for pure gas.
    solid_T : array_like, optional
        Initial solid temperature (default: the gas temperature).
    model, numerics : Model, Numerics
        Options as in a :class:`~shockbed.scene.Scene`.
    bc_left, bc_right : {"wall", "transmissive", "reservoir"}
        Boundary conditions ("reservoir" only on the right: fixed density and
        pressure given by ``reservoir``).
    probe_cells, probe_weights : sequence
        Probe stencils from :func:`shockbed.models.common.probe_stencil`.
    sample_t0, sample_dt : float
        Sample grid of the probes (``sample_dt`` None: no probes sampled).
    field_stride, field_t0, field_dt, field_cells :
        Pressure field every ``field_stride`` cells on a time grid (0: off), for
        the first ``field_cells`` cells (default: all).
    max_steps : int
        Safety limit.
    skip_uniform : bool
        Leave cells holding the undisturbed far state out of the update (exact).
    transport : shockbed.gas.GasProperties
        The gas's viscosity law and conductivity (default air); ``gamma`` and
        ``r_gas`` are passed on their own.

    Returns
    -------
    RunResult

    Raises
    ------
    SimulationError
        On a non-physical state (with time, cell, position and state) or an
        unsupported configuration at the porosity jump.
    """
    rho = np.array(rho, dtype=float)
    u = np.array(u, dtype=float)
    p = np.array(p, dtype=float)
    n = rho.size
    porous = porous or Porous(0, 1.0, 1.0, 1.0)
    if not 0 <= porous.n_cells <= n:
        raise ValueError(f"porous.n_cells = {porous.n_cells} must be in [0, {n}]")
    n_gap = porous.n_gap if porous.n_cells > 0 else 0
    if n_gap and not (0 < n_gap and n_gap + porous.n_cells < n):
        raise ValueError(f"porous.n_gap = {porous.n_gap}: a layer after a gap must end before "
                         f"the last cell, n_gap in [0, {n - porous.n_cells - 1}] for "
                         f"{porous.n_cells} porous cells of {n}")
    for name, value in (("bc_left", bc_left), ("bc_right", bc_right)):
        if value not in BC_CODES or (value == "reservoir" and name == "bc_left"):
            raise ValueError(f"{name} = {value!r}; choose one of {sorted(BC_CODES)} "
                             f"(reservoir: right only)")
    cell = np.arange(n)
    phi = np.where((cell >= n_gap) & (cell < n_gap + porous.n_cells), porous.eps, 1.0)
    q0 = phi * rho
    q1 = q0 * u
    q2 = phi * (p / (gamma - 1.0) + 0.5 * rho * u * u)
    tp = np.array(p / (rho * r_gas) if solid_T is None else solid_T, dtype=float) * np.ones(n)

    # this loop samples the probes only: without probes there are no sample times (which
    # also leaves the source steps merged, as a due sample needs the synchronised state)
    grid = sample_grid(n, t_end, sample_t0=sample_t0,
                       sample_dt=sample_dt if len(probe_cells) else None,
                       field_stride=field_stride, field_t0=field_t0, field_dt=field_dt,
                       field_cells=field_cells)
    samples = grid.probe_array(len(probe_cells))
    field_out = grid.field_array()
    (status, steps, t, bad, chokes), compile_s, wall = run_loop(stepper.advance, dict(
        q0=q0, q1=q1, q2=q2, tp=tp, n_gap=int(n_gap), n_layer=porous.n_cells, dx=float(dx),
        t_stop=float(t_end),
        cfl=float(numerics.cfl), gamma=gamma, r_gas=r_gas, k_gas=float(transport.k),
        visc=transport.kernel_viscosity(),
        flux=FLUX_CODES[numerics.flux], order=int(numerics.order),
        limiter=LIMITER_CODES[numerics.limiter], interface=INTERFACE_CODES[numerics.interface],
        time_integration=TIME_CODES[numerics.time_integration],
        eps=float(porous.eps), d=float(porous.d), solid_capacity=float(porous.solid_capacity),
        drag=DRAG_CODES[model.drag], heat=HEAT_CODES[model.heat_exchange],
        energy=ENERGY_CODES[model.energy_source], method=SOURCE_CODES[numerics.sources],
        ergun_a=float(model.ergun_A), ergun_b=float(model.ergun_B),
        nusselt=NUSSELT_CODES[model.nusselt_floor],
        bc_left=BC_CODES[bc_left], bc_right=BC_CODES[bc_right],
        rho_res=float(reservoir[0]), p_res=float(reservoir[1]),
        probe_cell=np.asarray(probe_cells, dtype=np.int64),
        probe_weight=np.asarray(probe_weights, dtype=float), samples=samples,
        field=field_out, max_steps=int(max_steps), skip_uniform=bool(skip_uniform),
        **grid.loop_args))
    _check_status(status, t, steps, bad, dx, phi, (q0, q1, q2), gamma,
                  max_steps, t_end)

    rho_f = q0 / phi
    u_f = q1 / q0
    p_f = (gamma - 1.0) * (q2 / phi - 0.5 * rho_f * u_f ** 2)
    return RunResult(
        rho=rho_f, u=u_f, p=p_f, solid_T=tp, conserved=(q0, q1, q2), samples=samples,
        sample_times=grid.sample_times(), field=field_out, field_times=grid.field_times(),
        field_x=grid.field_x(dx, n), steps=int(steps), wall_time_s=wall, chokes=int(chokes),
        compile_s=compile_s)


def _check_status(status, t, steps, bad, dx, phi, conserved, gamma, max_steps, t_end):
    """Raise the :class:`SimulationError` a failed run's status stands for (none if it ran)."""
    if status == STATUS_NONPHYSICAL:
        q0, q1, q2 = conserved
        ph = phi[bad]
        r_bad = q0[bad] / ph
        u_bad = q1[bad] / q0[bad]
        p_bad = (gamma - 1.0) * (q2[bad] / ph - 0.5 * r_bad * u_bad ** 2)
        raise SimulationError(
            f"non-physical state at t = {t:.6e} s (step {steps}) in cell {bad} "
            f"(x = {(bad + 0.5) * dx:.6g} m, {'layer' if ph < 1.0 else 'gas'}): "
            f"rho = {r_bad:.6g} kg/m3, u = {u_bad:.6g} m/s, p = {p_bad:.6g} Pa; "
            f"try a smaller numerics.cfl, numerics.sources = exact, or a finer grid")
    if status == STATUS_JUMP_UNSUPPORTED:
        raise SimulationError(
            f"supersonic flow at the porosity jump (face {bad}, x = {bad * dx:.6g} m) at "
            f"t = {t:.6e} s: the well-balanced jump solver handles subsonic and choked entry only")
    if status == STATUS_MAX_STEPS:
        raise SimulationError(f"max_steps = {max_steps} reached at t = {t:.6e} s of {t_end:.6e} s")
