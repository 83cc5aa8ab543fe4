"""Run the compiled kernel on any 1D problem: arrays in, arrays out.

This is the layer between the numerical kernels (plain arrays, integer codes)
and the scenes of the paper (:mod:`shockbed.models.euler`).  Verification
tests use it directly for Sod, closed tubes, rest states and the Darcy limit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ... import gas
from ...numerics import stepper
from ...numerics.fluxes import FLUX_CODES
from ...numerics.porosity_jump import INTERFACE_CODES
from ...numerics.reconstruction import LIMITER_CODES
from ...numerics.sources import DRAG_CODES, ENERGY_CODES, HEAT_CODES, NUSSELT_CODES, SOURCE_CODES
from ...numerics.stepper import TIME_CODES
from ...scene import Model, Numerics
from ..common import SimulationError, compile_loop

BCS = {"wall": stepper.BC_WALL, "transmissive": stepper.BC_TRANSMISSIVE,
       "reservoir": stepper.BC_RESERVOIR}


@dataclass(frozen=True)
class Porous:
    """The porous cells next to the left boundary.

    Parameters
    ----------
    n_cells : int
        Number of porous cells (cells 0 .. n_cells-1).
    eps : float
        Porosity.
    d : float
        Particle diameter in m.
    solid_capacity : float
        Solid heat capacity per mixture volume, (1 - eps) rho_p c_s, J/(m^3 K).
    """

    n_cells: int
    eps: float
    d: float
    solid_capacity: float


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
        Porous cells at the left end; None for pure gas.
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
    for name, value in (("bc_left", bc_left), ("bc_right", bc_right)):
        if value not in BCS or (value == "reservoir" and name == "bc_left"):
            raise ValueError(f"{name} = {value!r}; choose one of {sorted(BCS)} (reservoir: right only)")
    phi = np.where(np.arange(n) < porous.n_cells, porous.eps, 1.0)
    q0 = phi * rho
    q1 = q0 * u
    q2 = phi * (p / (gamma - 1.0) + 0.5 * rho * u * u)
    tp = np.array(p / (rho * r_gas) if solid_T is None else solid_T, dtype=float) * np.ones(n)

    n_probes = len(probe_cells)
    if sample_dt is None or n_probes == 0:
        n_samples, sample_dt = 0, 1.0
    else:
        n_samples = int(np.floor((t_end - sample_t0) / sample_dt * (1 + 1e-12))) + 1
    samples = np.zeros((n_probes, 3, max(n_samples, 0)))
    if field_stride and field_dt:
        n_fx = min(n, field_cells or n) // field_stride
        n_ft = int(np.floor((t_end - field_t0) / field_dt * (1 + 1e-12))) + 1
    else:
        field_stride, field_dt, n_fx, n_ft = 1, 1.0, 0, 0
    field_out = np.zeros((n_ft, n_fx))

    args = [q0, q1, q2, tp, porous.n_cells, float(dx), float(t_end), float(numerics.cfl),
        gamma, r_gas, float(transport.k), transport.kernel_viscosity(),
        FLUX_CODES[numerics.flux], int(numerics.order), LIMITER_CODES[numerics.limiter],
        INTERFACE_CODES[numerics.interface], TIME_CODES[numerics.time_integration],
        float(porous.eps), float(porous.d), float(porous.solid_capacity),
        DRAG_CODES[model.drag], HEAT_CODES[model.heat_exchange], ENERGY_CODES[model.energy_source],
        SOURCE_CODES[numerics.sources], float(model.ergun_A), float(model.ergun_B),
        BCS[bc_left], BCS[bc_right], float(reservoir[0]), float(reservoir[1]),
        np.asarray(probe_cells, dtype=np.int64), np.asarray(probe_weights, dtype=float),
        float(sample_t0), float(sample_dt), samples,
        int(field_stride), float(field_t0), float(field_dt), field_out, int(max_steps),
        bool(skip_uniform), NUSSELT_CODES[model.nusselt_floor]]
    compile_s = compile_loop(stepper.advance, args)
    start = time.perf_counter()
    status, steps, t, bad, chokes = stepper.advance(*args)
    wall = time.perf_counter() - start

    if status == stepper.STATUS_NONPHYSICAL:
        ph = phi[bad]
        r_bad = q0[bad] / ph
        u_bad = q1[bad] / q0[bad]
        p_bad = (gamma - 1.0) * (q2[bad] / ph - 0.5 * r_bad * u_bad ** 2)
        raise SimulationError(
            f"non-physical state at t = {t:.6e} s (step {steps}) in cell {bad} "
            f"(x = {(bad + 0.5) * dx:.6g} m, {'layer' if bad < porous.n_cells else 'gas'}): "
            f"rho = {r_bad:.6g} kg/m3, u = {u_bad:.6g} m/s, p = {p_bad:.6g} Pa; "
            f"try a smaller numerics.cfl, numerics.sources = exact, or a finer grid")
    if status == stepper.STATUS_JUMP_UNSUPPORTED:
        raise SimulationError(
            f"supersonic flow at the porosity jump (face {bad}, x = {bad * dx:.6g} m) at "
            f"t = {t:.6e} s: the well-balanced jump solver handles subsonic and choked entry only")
    if status == stepper.STATUS_MAX_STEPS:
        raise SimulationError(f"max_steps = {max_steps} reached at t = {t:.6e} s of {t_end:.6e} s")

    rho_f = q0 / phi
    u_f = q1 / q0
    p_f = (gamma - 1.0) * (q2 / phi - 0.5 * rho_f * u_f ** 2)
    centres = (np.arange(n) + 0.5) * dx
    return RunResult(
        rho=rho_f, u=u_f, p=p_f, solid_T=tp, conserved=(q0, q1, q2), samples=samples,
        sample_times=sample_t0 + sample_dt * np.arange(n_samples),
        field=field_out, field_times=field_t0 + field_dt * np.arange(n_ft),
        field_x=centres[field_stride // 2::field_stride][:n_fx],
        steps=int(steps), wall_time_s=wall, chokes=int(chokes), compile_s=compile_s)
