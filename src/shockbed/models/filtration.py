"""The reduced filtration level: Darcy-Forchheimer gas flow in the layer, implicit in time.

For the late, filtration-dominated part of the end-wall signal (the paper's
section 4.3) gas inertia in the pores is negligible once the drag relaxation
time has passed, and the momentum balance reduces to the quasi-steady
Darcy-Forchheimer law for the superficial velocity U,

    -dp/dx = a U + b rho |U| U,    a = A mu (1-eps)^2 / (eps^3 d^2),
                                   b = B (1-eps) / (eps^3 d)

(Ergun [7] with the interstitial velocity U/eps), which with mass
conservation ``eps d(rho)/dt + d(rho U)/dx = 0`` and a gas law rho(p) gives
one parabolic equation for p.  It is solved on the layer's cells with BDF2
(backward Euler for the first step), Picard iterations on the lagged
coefficients and one tridiagonal solve per iteration: stable for any step,
so the step is chosen for accuracy (``numerics.filtration_dt_us``), not by a
CFL limit.  Gas law: ``isothermal`` at the solid temperature (fast exchange
with a solid of ~1000 times the gas's heat capacity; the level used for
``model.heat_exchange`` = colburn or isothermal) or ``polytropic``
(isentropic compression of the initial gas, for ``heat_exchange = none``;
the different entropy of the gas that enters is ignored).  Temperature and
viscosity in the layer are the solid's (T1).

Driving at the layer surface (face x = L), two modes:

``pressure``
    a prescribed surface-pressure history (tests, or a history taken from a
    full run);
``column``
    the gas column: its state at the surface is connected to the incident
    post-shock state 2 by the exact wave relation of a wave running up the
    column (shock branch above p2, isentropic below; Toro's pressure
    function), u_s = -u2 + f_2(p_s), and the superficial mass flux is
    continuous.  It is exact for the first reflection (a Riemann problem)
    and for the final state (u_s = 0 gives p_s = p5, the paper's P6), and
    ignores the entropy changes of the later, weaker waves.

The trace at G is carried from the surface along C+ characteristics of the
wave state (simple-wave approximation; the first front travels at the shock
speed of the first surface jump).  Gas inertia at the impact, the
transmitted shock and the pressure jump at the porosity step are absent by
construction: the level is meant for the filtration part, and the model
hierarchy study measures where it is good enough.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from .. import gas
from ..numerics._jit import inline_kernel, kernel
from ..scene import Scene
from .common import (ProbeRun, SimulationError, covered_probes, first_sample, grid_count,
                     kernel_args, layer_grid, probe_stencil)

LAW_ISOTHERMAL = 0
LAW_POLYTROPIC = 1
MODE_PRESSURE = 0
MODE_COLUMN = 1

STATUS_OK = 0
STATUS_NO_CONVERGENCE = 1


# ------------------------------------------------------------------ kernels
@kernel
def _density(p, law, rt, rho_ref, p_ref, gamma):
    """Gas density and its derivative d(rho)/dp."""
    if law == LAW_ISOTHERMAL:
        return p / rt, 1.0 / rt
    rho = rho_ref * (p / p_ref) ** (1.0 / gamma)
    return rho, rho / (gamma * p)


@kernel
def _conductance(rho, grad, a_lin, b_quad):
    """K with U = -K dp/dx from a U + b rho |U| U = -dp/dx (the root with U grad < 0)."""
    return 2.0 / (a_lin + math.sqrt(a_lin * a_lin + 4.0 * b_quad * rho * abs(grad)))


@kernel
def wave_state(p, rho2, u2, p2, a2, gamma):
    """State behind a wave running up the column into the incident state 2.

    Parameters
    ----------
    p : float
        Pressure behind the wave (at the layer surface).
    rho2, u2, p2, a2 : float
        State 2; ``u2`` is the speed of its flow towards the end-wall.
    gamma : float
        Ratio of specific heats.

    Returns
    -------
    tuple
        (velocity towards the end-wall, density, d(velocity)/dp, d(density)/dp):
        u2 - f_2(p) with Toro's pressure function f_2 (shock above p2,
        isentropic rarefaction below).
    """
    if p > p2:
        aa = 2.0 / ((gamma + 1.0) * rho2)
        bb = (gamma - 1.0) / (gamma + 1.0) * p2
        q = math.sqrt(aa / (p + bb))
        f = (p - p2) * q
        df = q * (1.0 - 0.5 * (p - p2) / (p + bb))
        g = (gamma - 1.0) / (gamma + 1.0)
        r = p / p2
        rho = rho2 * (r + g) / (g * r + 1.0)
        drho = rho2 / p2 * (1.0 - g * g) / (g * r + 1.0) ** 2
    else:
        e = (gamma - 1.0) / (2.0 * gamma)
        f = 2.0 * a2 / (gamma - 1.0) * ((p / p2) ** e - 1.0)
        df = (p / p2) ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho2 * a2)
        rho = rho2 * (p / p2) ** (1.0 / gamma)
        drho = rho / (gamma * p)
    return u2 - f, rho, -df, drho


@kernel
def _drive(t, drive_t, drive_p):
    """Linear interpolation of the prescribed surface pressure (held beyond the ends)."""
    n = drive_t.shape[0]
    if t <= drive_t[0]:
        return drive_p[0]
    if t >= drive_t[n - 1]:
        return drive_p[n - 1]
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if drive_t[mid] <= t:
            lo = mid
        else:
            hi = mid
    w = (t - drive_t[lo]) / (drive_t[hi] - drive_t[lo])
    return drive_p[lo] + w * (drive_p[hi] - drive_p[lo])


@kernel
def _velocities(p, ps, dx, law, rt, rho_ref, p_ref, gamma, a_lin, b_quad, eps, out):
    """Interstitial velocity at the cell centres (positive away from the end-wall)."""
    n = p.shape[0]
    left = 0.0                      # the end-wall face
    for i in range(n):
        if i < n - 1:
            r0, _ = _density(p[i], law, rt, rho_ref, p_ref, gamma)
            r1, _ = _density(p[i + 1], law, rt, rho_ref, p_ref, gamma)
            g = (p[i + 1] - p[i]) / dx
            right = -_conductance(0.5 * (r0 + r1), g, a_lin, b_quad) * g
        else:
            rs, _ = _density(ps, law, rt, rho_ref, p_ref, gamma)
            g = (ps - p[i]) / (0.5 * dx)
            right = -_conductance(rs, g, a_lin, b_quad) * g
        out[i] = 0.5 * (left + right) / eps
        left = right


@inline_kernel
def _assemble(star, rho_old, rho_old2, ps, c0, c1, c2, dx, dt, eps, a_lin, b_quad,
              law, rt, rho_ref, p_ref, gamma, cf, lower, diag, upper, rhs):
    """Tridiagonal rows of the BDF mass balance of every cell, linearised about ``star``.

    ``cf`` receives the face conductances rho K / dx; the surface face is left
    to the caller, which gets its conductance (half a cell) as the return value.
    """
    n = star.shape[0]
    for i in range(n - 1):
        r0, _ = _density(star[i], law, rt, rho_ref, p_ref, gamma)
        r1, _ = _density(star[i + 1], law, rt, rho_ref, p_ref, gamma)
        rf = 0.5 * (r0 + r1)
        g = (star[i + 1] - star[i]) / dx
        cf[i] = rf * _conductance(rf, g, a_lin, b_quad) / dx
    rs, _ = _density(ps, law, rt, rho_ref, p_ref, gamma)
    gs = (ps - star[n - 1]) / (0.5 * dx)
    c_surface = rs * _conductance(rs, gs, a_lin, b_quad) / (0.5 * dx)
    for i in range(n):
        rho, drho = _density(star[i], law, rt, rho_ref, p_ref, gamma)
        s = eps * dx * c0 * drho / dt
        left = cf[i - 1] if i > 0 else 0.0
        right = cf[i] if i < n - 1 else 0.0
        lower[i] = -left
        upper[i] = -right
        diag[i] = s + left + right
        rhs[i] = s * star[i] - eps * dx * (c0 * rho - c1 * rho_old[i]
                                           + c2 * rho_old2[i]) / dt
    return c_surface


@inline_kernel
def _couple_column(ps, c_surface, rho2, u2, p2, a2, gamma, diag, rhs):
    """Close the last row with the wave relation of the column, linearised about ``ps``.

    The mass flux into the layer, c_surface (ps - p_last) with c_surface the
    surface face's conductance, equals the flux mg(ps) of the wave state
    behind the surface; eliminating ps leaves a term in the last row.
    Returns (mg, dmg/dps, c_surface - dmg/dps) for the update of ps.
    """
    n = diag.shape[0]
    ug, rg, dug, drg = wave_state(ps, rho2, u2, p2, a2, gamma)
    mg = rg * ug
    dmg = drg * ug + rg * dug          # < 0
    den = c_surface - dmg
    alpha = c_surface * (mg - dmg * ps) / den
    beta = c_surface * dmg / den
    diag[n - 1] += -beta
    rhs[n - 1] += alpha
    return mg, dmg, den


@inline_kernel
def _solve_tridiagonal(lower, diag, upper, rhs, x):
    """Thomas algorithm in place (``diag`` and ``rhs`` are overwritten); returns max |x_new - x|."""
    n = x.shape[0]
    for i in range(1, n):
        w = lower[i] / diag[i - 1]
        diag[i] -= w * upper[i - 1]
        rhs[i] -= w * rhs[i - 1]
    new_last = rhs[n - 1] / diag[n - 1]
    change = abs(new_last - x[n - 1])
    x[n - 1] = new_last
    for i in range(n - 2, -1, -1):
        v = (rhs[i] - upper[i] * x[i + 1]) / diag[i]
        d = abs(v - x[i])
        if d > change:
            change = d
        x[i] = v
    return change


@inline_kernel
def _sample_probes(p_old, p_new, vel_old, vel_new, frac, law, rt, rho_ref, p_ref, gamma, r_gas,
                   probe_cell, probe_weight, samples, k):
    """Write sample ``k`` of every probe: linear in space (stencil) and in time (``frac``)."""
    n = p_new.shape[0]
    for j in range(probe_cell.shape[0]):
        c = probe_cell[j]
        c1 = min(c + 1, n - 1)
        w = probe_weight[j]
        a_old = (1.0 - w) * p_old[c] + w * p_old[c1]
        a_new = (1.0 - w) * p_new[c] + w * p_new[c1]
        pv = a_old + frac * (a_new - a_old)
        rv, _ = _density(pv, law, rt, rho_ref, p_ref, gamma)
        v_old = (1.0 - w) * vel_old[c] + w * vel_old[c1]
        v_new = (1.0 - w) * vel_new[c] + w * vel_new[c1]
        samples[j, 0, k] = pv
        samples[j, 1, k] = pv / (rv * r_gas)
        samples[j, 2, k] = v_old + frac * (v_new - v_old)


@kernel
def advance(p, dx, dt, n_steps, eps, a_lin, b_quad, law, rt, rho_ref, p_ref, gamma, r_gas,
            mode, drive_t, drive_p, rho2, u2, p2, a2, ps0,
            probe_cell, probe_weight, sample_t, samples, history, tol, max_iter):
    """Integrate the filtration equation over ``n_steps`` steps of ``dt`` in place.

    Each step (BDF2; backward Euler for the first) solves the implicit mass
    balance by Picard iteration: linearise about the iterate
    (:func:`_assemble`), couple the surface (a prescribed pressure, or the
    wave relation of the column: :func:`_couple_column`), solve the
    tridiagonal system (:func:`_solve_tridiagonal`), until no pressure changes
    by more than ``tol * p_ref``.  Then the surface history and the probe
    samples of the step are recorded (:func:`_sample_probes`).

    Parameters
    ----------
    p : ndarray
        Pressure at the cell centres (cell 0 at the end-wall), updated in place.
    dx, dt : float
        Cell size (m) and time step (s).
    n_steps : int
        Number of steps (t runs from 0 to n_steps * dt).
    eps, a_lin, b_quad : float
        Porosity and the Darcy (1/(m^2) * Pa s) and Forchheimer (1/m) coefficients.
    law : int
        LAW_ISOTHERMAL (rho = p / rt) or LAW_POLYTROPIC (rho_ref (p/p_ref)^(1/gamma)).
    rt, rho_ref, p_ref, gamma, r_gas : float
        Gas-law constants (rt = R T of the isothermal law).
    mode : int
        MODE_PRESSURE (surface pressure from ``drive_t``, ``drive_p``) or
        MODE_COLUMN (wave relation to state ``rho2, u2, p2, a2``).
    ps0 : float
        First guess of the surface pressure.
    probe_cell, probe_weight : ndarray
        Probe stencils (cells of the layer).
    sample_t, samples : ndarray
        Sample times (ascending, >= 0) and output (n_probes, 3, n_samples):
        pressure, temperature, interstitial velocity.
    history : ndarray
        (n_steps + 1, 3) output: time, surface pressure, superficial mass flux
        into the layer (kg/m^2/s) after each step (row 0: t = 0, the first
        step's surface values).
    tol : float
        Picard iterations stop when no pressure changes by more than tol * p_ref.
    max_iter : int
        Iteration limit per step.

    Returns
    -------
    tuple
        (status, steps done, total Picard iterations).
    """
    n = p.shape[0]
    rho_old = np.empty(n)
    rho_old2 = np.empty(n)
    star = p.copy()
    lower = np.empty(n)
    diag = np.empty(n)
    upper = np.empty(n)
    rhs = np.empty(n)
    cf = np.empty(n)
    vel_old = np.zeros(n)
    vel_new = np.zeros(n)
    p_prev = p.copy()
    for i in range(n):
        rho_old[i], _ = _density(p[i], law, rt, rho_ref, p_ref, gamma)
        rho_old2[i] = rho_old[i]
    n_samples = sample_t.shape[0]
    next_sample = 0
    # samples at t = 0 (before any step): the initial state, at rest
    while next_sample < n_samples and sample_t[next_sample] <= 0.0:
        _sample_probes(p, p, vel_new, vel_new, 0.0, law, rt, rho_ref, p_ref, gamma, r_gas,
                       probe_cell, probe_weight, samples, next_sample)
        next_sample += 1
    ps = ps0
    iterations = 0
    for step in range(n_steps):
        t_new = (step + 1) * dt
        if step == 0:
            c0, c1, c2 = 1.0, 1.0, 0.0
        else:
            c0, c1, c2 = 1.5, 2.0, 0.5
        for i in range(n):
            star[i] = p[i]
        if mode == MODE_PRESSURE:
            ps = _drive(t_new, drive_t, drive_p)
        converged = False
        for it in range(max_iter):
            iterations += 1
            c_surface = _assemble(star, rho_old, rho_old2, ps, c0, c1, c2, dx, dt, eps, a_lin,
                                  b_quad, law, rt, rho_ref, p_ref, gamma, cf, lower, diag, upper,
                                  rhs)
            if mode == MODE_PRESSURE:
                diag[n - 1] += c_surface
                rhs[n - 1] += c_surface * ps
            else:
                mg, dmg, den = _couple_column(ps, c_surface, rho2, u2, p2, a2, gamma, diag, rhs)
            change = _solve_tridiagonal(lower, diag, upper, rhs, star)
            if mode == MODE_COLUMN:
                ps_new = (mg - dmg * ps + c_surface * star[n - 1]) / den
                d = abs(ps_new - ps)
                if d > change:
                    change = d
                ps = ps_new
            if change <= tol * p_ref:
                converged = True
                break
        if not converged:
            return STATUS_NO_CONVERGENCE, step, iterations
        # the step's surface values, then the new time level
        rs, _ = _density(ps, law, rt, rho_ref, p_ref, gamma)
        gs = (ps - star[n - 1]) / (0.5 * dx)
        m_in = rs * _conductance(rs, gs, a_lin, b_quad) * gs
        if step == 0:
            history[0, 0] = 0.0
            history[0, 1] = ps
            history[0, 2] = m_in
        history[step + 1, 0] = t_new
        history[step + 1, 1] = ps
        history[step + 1, 2] = m_in
        for i in range(n):
            p_prev[i] = p[i]
            rho_old2[i] = rho_old[i]
            p[i] = star[i]
            rho_old[i], _ = _density(p[i], law, rt, rho_ref, p_ref, gamma)
            vel_old[i] = vel_new[i]
        _velocities(p, ps, dx, law, rt, rho_ref, p_ref, gamma, a_lin, b_quad, eps, vel_new)
        t_old = t_new - dt
        while next_sample < n_samples and sample_t[next_sample] <= t_new * (1.0 + 1e-14):
            _sample_probes(p_prev, p, vel_old, vel_new, (sample_t[next_sample] - t_old) / dt,
                           law, rt, rho_ref, p_ref, gamma, r_gas, probe_cell, probe_weight,
                           samples, next_sample)
            next_sample += 1
    return STATUS_OK, n_steps, iterations


# ------------------------------------------------------------------ Python API
LAWS = {"isothermal": LAW_ISOTHERMAL, "polytropic": LAW_POLYTROPIC}


def coefficients(eps, d, mu, ergun_a=180.0, ergun_b=1.8):
    """Darcy and Forchheimer coefficients of -dp/dx = a U + b rho |U| U (superficial U).

    Parameters
    ----------
    eps, d, mu : float
        Porosity, particle diameter (m), gas viscosity (Pa s).
    ergun_a, ergun_b : float
        Ergun constants A and B (B = 0: Darcy).

    Returns
    -------
    (float, float)
        a = A mu (1-eps)^2/(eps^3 d^2) = mu / f (Pa s/m^2) and b = B (1-eps)/(eps^3 d) (1/m).
    """
    a = ergun_a * mu * (1.0 - eps) ** 2 / (eps ** 3 * d * d)
    b = ergun_b * (1.0 - eps) / (eps ** 3 * d)
    return a, b


class FiltrationResult:
    """Final pressure, probe samples, surface history and cost of one filtration run.

    Attributes
    ----------
    p : ndarray
        Final pressure at the cell centres (cell 0 at the end-wall).
    samples : ndarray
        (n_probes, 3, n_samples): pressure, temperature, interstitial velocity.
    history : ndarray
        (n_steps + 1, 3): time, surface pressure, mass flux into the layer.
    steps, iterations : int
        Time steps and Picard iterations in total.
    wall_time_s : float
        Time of the compiled loop.
    """

    def __init__(self, p, samples, history, steps, iterations, wall_time_s):
        self.p = p
        self.samples = samples
        self.history = history
        self.steps = steps
        self.iterations = iterations
        self.wall_time_s = wall_time_s


def run(p0, dx, t_end, dt, *, eps, d, ergun_a=180.0, ergun_b=1.8, T_solid=293.0,
        law="isothermal", drive=None, column=None, probe_cells=(), probe_weights=(),
        sample_times=(), tol=1e-10, max_iter=200, gamma=gas.GAMMA, r_gas=gas.R_AIR):
    """Integrate the Darcy-Forchheimer filtration equation in a layer on a rigid wall.

    Parameters
    ----------
    p0 : array_like
        Initial pressure at the cell centres, cell 0 next to the end-wall (Pa).
    dx : float
        Cell size (m); the layer surface is the right face of the last cell.
    t_end, dt : float
        End time and (largest) time step (s); the step is shortened to divide t_end.
    eps, d : float
        Porosity and particle diameter (m).
    ergun_a, ergun_b : float
        Ergun constants (``ergun_b = 0``: Darcy's law).
    T_solid : float
        Gas temperature of the isothermal law and of the viscosity (K).
    law : {"isothermal", "polytropic"}
        Gas law in the layer (polytropic: isentropic from the initial pressure p0[0]).
    drive : (array_like, array_like), optional
        Times and surface pressures of the ``pressure`` mode.
    column : GasState, optional
        The incident state 2 of the ``column`` mode (exactly one of drive, column).
    probe_cells, probe_weights : sequence
        Probe stencils (see :func:`shockbed.models.common.probe_stencil`).
    sample_times : array_like
        Ascending sample times >= 0.
    tol, max_iter : float, int
        Picard convergence (relative to p0[0]) and iteration limit per step.

    Returns
    -------
    FiltrationResult

    Raises
    ------
    ValueError
        On inconsistent arguments.
    SimulationError
        If the Picard iteration does not converge in a step.
    """
    if (drive is None) == (column is None):
        raise ValueError("give exactly one of drive (pressure mode) or column (column mode)")
    if law not in LAWS:
        raise ValueError(f"law = {law!r}; choose one of {sorted(LAWS)}")
    if not (dt > 0.0 and t_end > 0.0 and dx > 0.0):
        raise ValueError("dx, dt and t_end must be > 0")
    p = np.array(p0, dtype=float)
    mu = float(gas.viscosity(T_solid))
    a_lin, b_quad = coefficients(eps, d, mu, ergun_a, ergun_b)
    n_steps = max(1, int(math.ceil(t_end / dt * (1.0 - 1e-12))))
    dt = t_end / n_steps
    p_ref = float(p[0])
    rt = r_gas * T_solid
    rho_ref = p_ref / rt
    if drive is not None:
        drive_t = np.asarray(drive[0], dtype=float)
        drive_p = np.asarray(drive[1], dtype=float)
        mode, state = MODE_PRESSURE, (1.0, 0.0, 1.0, 1.0)   # the column state is not read
        ps0 = float(drive_p[0])
    else:
        drive_t = drive_p = np.zeros(1)
        mode = MODE_COLUMN
        state = (column.rho, column.u, column.p, column.a)
        ps0 = float(column.p)
    rho2, u2, p2, a2 = map(float, state)
    sample_t = np.asarray(sample_times, dtype=float)
    if sample_t.size and (np.any(np.diff(sample_t) < 0) or sample_t[0] < 0):
        raise ValueError("sample_times must be ascending and >= 0")
    cells = np.asarray(probe_cells, dtype=np.int64)
    samples = np.zeros((cells.size, 3, sample_t.size))
    history = np.zeros((n_steps + 1, 3))
    args = kernel_args(advance, dict(
        p=p, dx=float(dx), dt=float(dt), n_steps=int(n_steps), eps=float(eps), a_lin=a_lin,
        b_quad=b_quad, law=LAWS[law], rt=rt, rho_ref=rho_ref, p_ref=p_ref, gamma=float(gamma),
        r_gas=float(r_gas), mode=mode, drive_t=drive_t, drive_p=drive_p, rho2=rho2, u2=u2,
        p2=p2, a2=a2, ps0=ps0, probe_cell=cells,
        probe_weight=np.asarray(probe_weights, dtype=float), sample_t=sample_t,
        samples=samples, history=history, tol=float(tol), max_iter=int(max_iter)))
    # the first call's compilation is part of the time (the level reports compile_s = 0)
    start = _time.perf_counter()
    status, steps, iterations = advance(*args)
    wall = _time.perf_counter() - start
    if status != STATUS_OK:
        raise SimulationError(f"filtration: Picard iteration did not converge in step {steps} "
                              f"(t = {(steps + 1) * dt:.6e} s); try a smaller "
                              "numerics.filtration_dt_us")
    return FiltrationResult(p, samples, history, int(steps), int(iterations), wall)


def column_trace(times, history, distance, state2, state1, shock_speed, gamma=gas.GAMMA,
                 r_gas=gas.R_AIR):
    """Pressure, temperature and velocity at a height ``distance`` above the layer surface.

    Simple-wave carriage of the surface states along C+ characteristics: the
    incident shock passes at t = -distance / shock_speed; the first front
    travels at the shock speed of the first surface jump relative to state 2;
    after it, the state emitted at the latest time tau with
    tau + distance / (u + a)(tau) <= t (the envelope handles crossings).

    Parameters
    ----------
    times : array_like
        Sample times (t = 0 when the incident shock reaches the surface).
    history : ndarray
        (n, 3) time, surface pressure, mass flux (:class:`FiltrationResult`).
    distance : float
        Height above the surface (m), > 0.
    state2, state1 : GasState
        Incident post-shock and ambient states.
    shock_speed : float
        Incident shock speed (m/s).

    Returns
    -------
    ndarray
        (3, n_times): pressure, temperature, velocity (positive away from the wall).
    """
    t = np.asarray(times, dtype=float)
    tk, ps = history[:, 0], history[:, 1]
    rho2, u2, p2, a2 = state2.rho, state2.u, state2.p, state2.a
    u_toward = np.empty(ps.size)
    rho = np.empty(ps.size)
    for k, pk in enumerate(ps):
        u_toward[k], rho[k], _, _ = wave_state(float(pk), rho2, u2, p2, a2, gamma)
    ux = -u_toward
    speed = ux + np.sqrt(gamma * ps / rho)
    if ps[0] > p2:
        front = -u2 + a2 * math.sqrt((gamma + 1.0) / (2.0 * gamma) * ps[0] / p2
                                     + (gamma - 1.0) / (2.0 * gamma))
    else:
        front = speed[0]
    t_front = distance / front
    arrival = tk + distance / speed
    envelope = np.minimum.accumulate(arrival[::-1])[::-1]
    tau = np.interp(t, envelope, tk)
    out = np.empty((3, t.size))
    p_t = np.interp(tau, tk, ps)
    r_t = np.interp(tau, tk, rho)
    out[0] = p_t
    out[1] = p_t / (r_t * r_gas)
    out[2] = np.interp(tau, tk, ux)
    before = t < t_front
    out[0][before], out[1][before], out[2][before] = p2, state2.T, -u2
    ahead = t < -distance / shock_speed
    out[0][ahead], out[1][ahead], out[2][ahead] = state1.p, state1.T, 0.0
    return out


# ------------------------------------------------------------------ the level
LEVEL = "filtration"

#: the filtration level computes a layer on the end-wall only (its pressure equation has no gap)
OFFSET = False

#: the scene fields this level reads (a section name: all its fields)
READS = ("ms", "layer", "ambient", "probes", "geometry.tube", "geometry.shock_offset_mm",
         "model.drag", "model.heat_exchange", "model.ergun_A", "model.ergun_B",
         "numerics.cells_per_mm", "numerics.filtration_dt_us",
         "output.t_end_ms", "output.sample_us")


@dataclass
class Setup:
    """A scene's layer ready to run: grid, gas law, incident state, probes and sample grid."""

    scene: Scene
    dx: float
    n_layer: int
    law: str                      # "isothermal" or "polytropic"
    state1: gas.GasState          # ambient
    state2: gas.GasState          # behind the incident shock
    shock_speed: float
    times: np.ndarray             # sample times (t = 0 when the shock reaches the surface)
    probes: tuple                 # names, x, names left out
    cells: list                   # stencils of the in-layer probes
    weights: list


def build(scene: Scene) -> Setup:
    """The layer grid, gas law, incident state, probe stencils and sample grid of a scene.

    The gas law is polytropic for an adiabatic gas (``model.heat_exchange = none``),
    isothermal at the solid temperature otherwise.
    """
    amb = scene.ambient
    dx, n_layer = layer_grid(scene)
    depth = n_layer * dx
    out = scene.output
    sample_dt = out.sample_us * 1e-6
    first = first_sample(scene, dx, n_layer, sample_dt)
    n_samples = grid_count(first * sample_dt, out.t_end_ms * 1e-3, sample_dt)
    names, xs, left_out = covered_probes(scene, depth)
    stencils = [probe_stencil(x, dx, 0, n_layer - 1) for x in xs if x <= depth]
    return Setup(scene=scene, dx=dx, n_layer=n_layer,
                 law="polytropic" if scene.model.heat_exchange == "none" else "isothermal",
                 state1=gas.GasState(amb.p1, amb.T1),
                 state2=gas.normal_shock(scene.ms, amb.p1, amb.T1),
                 shock_speed=scene.ms * float(gas.sound_speed(amb.T1)),
                 times=(first + np.arange(n_samples)) * sample_dt,
                 probes=(names, xs, left_out),
                 cells=[c for c, _ in stencils], weights=[w for _, w in stencils])


def solve(setup: Setup, progress=None) -> ProbeRun:
    """Run a built scene at the filtration level and return its probe traces.

    In-layer probes read the filtration solution (ambient state before the
    shock arrives); probes above the layer get the column trace
    (:func:`column_trace`).

    Raises
    ------
    SimulationError
        If the Picard iteration does not converge in a step.
    """
    scene, dx, n_layer = setup.scene, setup.dx, setup.n_layer
    material, d_mm, eps, _ = scene.layer.props
    amb, model, out = scene.ambient, scene.model, scene.output
    depth = n_layer * dx
    times = setup.times
    later = times >= 0.0
    names, xs, left_out = setup.probes
    if progress:
        progress(f"{material.id} L={scene.layer.depth_mm:g} mm (filtration, {setup.law}): "
                 f"{n_layer} cells, dx={dx * 1e3:.4g} mm, "
                 f"dt={scene.numerics.filtration_dt_us:g} us, to t={out.t_end_ms:g} ms")
    res = run(np.full(n_layer, amb.p1), dx, out.t_end_ms * 1e-3,
              scene.numerics.filtration_dt_us * 1e-6,
              eps=eps, d=d_mm * 1e-3, ergun_a=model.ergun_A,
              ergun_b=model.ergun_B if model.drag == "ergun" else 0.0, T_solid=amb.T1,
              law=setup.law, column=setup.state2, probe_cells=setup.cells,
              probe_weights=setup.weights, sample_times=times[later])
    samples = np.empty((len(names), 3, times.size))
    j = 0
    for i, x in enumerate(xs):
        if x > depth:
            samples[i] = column_trace(times, res.history, x - depth, setup.state2, setup.state1,
                                      setup.shock_speed)
            continue
        samples[i, 0, ~later], samples[i, 1, ~later], samples[i, 2, ~later] = amb.p1, amb.T1, 0.0
        samples[i, :, later] = res.samples[j].T
        j += 1
    attrs = {
        "cells": int(n_layer), "cells_layer": int(n_layer), "dx": float(dx),
        "steps": int(res.steps), "picard_iterations": int(res.iterations),
        "wall_time_s": float(res.wall_time_s),
        "cell_updates_per_s": float(n_layer * res.steps / max(res.wall_time_s, 1e-12)),
        "jump_choked_steps": 0, "compile_s": 0.0,
        "probes_not_covered": " ".join(left_out),
        "filtration_law": setup.law,
        "filtration_column": "wave relation to the incident state 2 (simple-wave trace at G)",
    }
    return ProbeRun(names, xs, times, samples, attrs)
