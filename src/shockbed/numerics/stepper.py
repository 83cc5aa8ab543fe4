"""The compiled time loop: finite volumes, Strang-split sources, probe sampling.

Cells ``0 .. n_layer-1`` are porous (phi = eps), the rest pure gas (phi = 1);
cell 0 touches the left boundary (the end-wall).  The conserved variables are
superficial (per unit mixture volume): q0 = phi rho, q1 = phi rho u,
q2 = phi rho E.  One call of :func:`advance` runs the whole simulation; no
Python runs per step.
"""

import math

import numpy as np
from ._jit import kernel

from .fluxes import riemann_flux
from .porosity_jump import NAIVE, naive_fluxes, well_balanced_fluxes
from .reconstruction import hancock_predictor, limited_slope
from .sources import (DRAG_NONE, ENERGY_PAPER, HEAT_NONE, drag_rates, drag_velocity,
                      exchange_temperatures, heat_conductance, log_viscosity)

BC_WALL = 0
BC_TRANSMISSIVE = 1
BC_RESERVOIR = 2

STATUS_OK = 0
STATUS_NONPHYSICAL = 1
STATUS_JUMP_UNSUPPORTED = 2
STATUS_MAX_STEPS = 3

NG = 2  # ghost cells on each side


@kernel
def _apply_sources(q0, q1, q2, tp, n_layer, dt, eps, d, solid_capacity, drag, heat,
                   energy, method, ergun_a, ergun_b, gamma, r_gas, k_gas, heat_first):
    """One source substep of length dt in every porous cell.

    ``heat_first`` reverses the order of the two sources so that the two
    half-steps of a Strang step are mirror images (second order).
    """
    cv = r_gas / (gamma - 1.0)
    cp = cv + r_gas
    for i in range(n_layer):
        m = q0[i]
        rho = m / eps
        # viscosity frozen over the substep, evaluated once for both sources
        u = q1[i] / m
        log_mu = log_viscosity((q2[i] / m - 0.5 * u * u) / cv)
        for stage in range(2):
            if (stage == 0) == heat_first:
                if heat == HEAT_NONE:
                    continue
                u = q1[i] / m
                temp = (q2[i] / m - 0.5 * u * u) / cv
                cg = m * cv
                k = heat_conductance(rho, u, log_mu, eps, d, cp, k_gas)
                t_new, tp[i] = exchange_temperatures(temp, tp[i], cg, solid_capacity, k, dt, method)
                q2[i] += cg * (t_new - temp)
            else:
                if drag == DRAG_NONE:
                    continue
                u = q1[i] / m
                alpha, beta = drag_rates(rho, math.exp(log_mu), eps, d, drag, ergun_a, ergun_b)
                u_new = drag_velocity(u, alpha, beta, dt, method)
                q1[i] = m * u_new
                if energy == ENERGY_PAPER:
                    # printed [4]-[5]: drag work -F.V added to the gas, taken from the solid
                    work = 0.5 * m * (u * u - u_new * u_new)
                    q2[i] += work
                    tp[i] -= work / solid_capacity


@kernel
def _primitives(q0, q1, q2, r, u, p, n, n_layer, eps, gamma, lo, hi):
    """Primitive state of cells lo..hi-1 into the ghosted arrays.

    Returns (bad cell or -1, largest signal speed |u| + a).
    """
    smax = 0.0
    for i in range(lo, hi):
        phi = eps if i < n_layer else 1.0
        rho = q0[i] / phi
        vel = q1[i] / q0[i]
        pres = (gamma - 1.0) * (q2[i] / phi - 0.5 * rho * vel * vel)
        if not (rho > 0.0 and pres > 0.0 and math.isfinite(vel)):
            return i, smax
        k = i + NG
        r[k] = rho
        u[k] = vel
        p[k] = pres
        s = abs(vel) + math.sqrt(gamma * pres / rho)
        if s > smax:
            smax = s
    return -1, smax


@kernel
def _fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res):
    for g in range(NG):
        inner = NG + g          # mirror partner of ghost NG-1-g
        ghost = NG - 1 - g
        if bc_left == BC_WALL:
            r[ghost], u[ghost], p[ghost] = r[inner], -u[inner], p[inner]
        else:
            r[ghost], u[ghost], p[ghost] = r[NG], u[NG], p[NG]
        inner = NG + n - 1 - g
        ghost = NG + n + g
        if bc_right == BC_WALL:
            r[ghost], u[ghost], p[ghost] = r[inner], -u[inner], p[inner]
        elif bc_right == BC_RESERVOIR:
            r[ghost], u[ghost], p[ghost] = rho_res, u[NG + n - 1], p_res
        else:
            r[ghost], u[ghost], p[ghost] = r[NG + n - 1], u[NG + n - 1], p[NG + n - 1]


@kernel
def _sample(out, slot, probe_cell, probe_weight, r, u, p, r_gas, frac, prev):
    """Write the probe values at a sample time into ``out[:, :, slot]``.

    ``frac`` in [0, 1] interpolates linearly between the previous step's values
    (``prev``) and the current state.
    """
    for j in range(probe_cell.shape[0]):
        k = probe_cell[j] + NG
        w = probe_weight[j]
        pc = (1.0 - w) * p[k] + w * p[k + 1]
        tc = (1.0 - w) * p[k] / (r[k] * r_gas) + w * p[k + 1] / (r[k + 1] * r_gas)
        uc = (1.0 - w) * u[k] + w * u[k + 1]
        out[j, 0, slot] = prev[j, 0] + frac * (pc - prev[j, 0])
        out[j, 1, slot] = prev[j, 1] + frac * (tc - prev[j, 1])
        out[j, 2, slot] = prev[j, 2] + frac * (uc - prev[j, 2])


@kernel
def advance(q0, q1, q2, tp, n_layer, dx, t_stop, cfl, gamma, r_gas, k_gas,
            flux, order, limiter, interface,
            eps, d, solid_capacity, drag, heat, energy, method, ergun_a, ergun_b,
            bc_left, bc_right, rho_res, p_res,
            probe_cell, probe_weight, sample_t0, sample_dt, samples,
            field_stride, field_t0, field_dt, field, max_steps):
    """Advance the state from t = 0 to ``t_stop`` in place.

    Parameters
    ----------
    q0, q1, q2 : ndarray
        Superficial conserved variables (n cells), updated in place.
    tp : ndarray
        Solid temperature (meaningful in the first ``n_layer`` cells).
    n_layer : int
        Number of porous cells next to the left boundary.
    dx, t_stop, cfl : float
        Cell size (m), end time (s), Courant number.
    gamma, r_gas, k_gas : float
        Gas properties.
    flux, order, limiter, interface : int
        Scheme codes (see ``fluxes``, ``reconstruction``, ``porosity_jump``);
        ``order`` is 1 (Godunov) or 2 (MUSCL-Hancock).
    eps, d, solid_capacity : float
        Porosity, particle diameter (m), solid heat capacity per mixture volume
        (1-eps) rho_p c_s (J/m^3/K).
    drag, heat, energy, method : int
        Source model codes (see ``sources``).
    ergun_a, ergun_b : float
        Ergun constants A and B.
    bc_left, bc_right : int
        BC_WALL, BC_TRANSMISSIVE or BC_RESERVOIR (right only: fixed rho, p).
    rho_res, p_res : float
        Reservoir state for BC_RESERVOIR.
    probe_cell, probe_weight : ndarray
        Left cell of each probe's interpolation pair and the weight of the right one.
    sample_t0, sample_dt : float
        First sample time and sample interval; ``samples`` has shape
        (n_probes, 3, n_samples) for pressure, temperature and velocity.
    field_stride, field_t0, field_dt, field :
        Pressure-field output every ``field_stride`` cells into ``field``
        (n_times, n_cells // field_stride); a zero-size array disables it.
    max_steps : int
        Safety limit on the number of steps.

    Returns
    -------
    tuple
        (status, steps, t, bad_cell, jump_chokes): status is one of STATUS_*,
        ``bad_cell`` the first cell with a non-physical state (or -1), and
        ``jump_chokes`` the number of steps in which the layer entry choked.
    """
    n = q0.shape[0]
    ng = n + 2 * NG
    r = np.empty(ng)
    u = np.empty(ng)
    p = np.empty(ng)
    # face values of every (ghosted) cell after the Hancock predictor
    rlf = np.empty(ng)
    ulf = np.empty(ng)
    plf = np.empty(ng)
    rrf = np.empty(ng)
    urf = np.empty(ng)
    prf = np.empty(ng)
    f0 = np.empty(n + 1)
    f1 = np.empty(n + 1)
    f2 = np.empty(n + 1)
    has_jump = 0 < n_layer < n
    has_sources = n_layer > 0 and (drag != DRAG_NONE or heat != HEAT_NONE)
    n_probes = probe_cell.shape[0]
    n_samples = samples.shape[2]
    prev = np.zeros((n_probes, 3))
    n_field_t = field.shape[0]
    n_field_x = field.shape[1] if n_field_t > 0 else 0
    field_prev = np.zeros(n_field_x)

    t = 0.0
    t_prev = 0.0
    steps = 0
    chokes = 0
    next_sample = 0
    next_field = 0
    # the first sample times can lie exactly at t = 0: frac = 1 uses the current state
    while True:
        bad, smax = _primitives(q0, q1, q2, r, u, p, n, n_layer, eps, gamma, 0, n)
        if bad >= 0:
            return STATUS_NONPHYSICAL, steps, t, bad, chokes
        _fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res)
        # probes and field at the sample times passed during the last step
        while next_sample < n_samples and sample_t0 + next_sample * sample_dt <= t * (1.0 + 1e-14):
            ts = sample_t0 + next_sample * sample_dt
            frac = 1.0 if t == t_prev else (ts - t_prev) / (t - t_prev)
            _sample(samples, next_sample, probe_cell, probe_weight, r, u, p, r_gas, frac, prev)
            next_sample += 1
        while next_field < n_field_t and field_t0 + next_field * field_dt <= t * (1.0 + 1e-14):
            tf = field_t0 + next_field * field_dt
            frac = 1.0 if t == t_prev else (tf - t_prev) / (t - t_prev)
            for j in range(n_field_x):
                pc = p[NG + j * field_stride + field_stride // 2]
                field[next_field, j] = field_prev[j] + frac * (pc - field_prev[j])
            next_field += 1
        if t >= t_stop:
            break
        if steps >= max_steps:
            return STATUS_MAX_STEPS, steps, t, -1, chokes
        for j in range(n_probes):
            k = probe_cell[j] + NG
            w = probe_weight[j]
            prev[j, 0] = (1.0 - w) * p[k] + w * p[k + 1]
            prev[j, 1] = (1.0 - w) * p[k] / (r[k] * r_gas) + w * p[k + 1] / (r[k + 1] * r_gas)
            prev[j, 2] = (1.0 - w) * u[k] + w * u[k + 1]
        for j in range(n_field_x):
            field_prev[j] = p[NG + j * field_stride + field_stride // 2]
        t_prev = t

        dt = cfl * dx / smax
        last = t + dt >= t_stop
        if last:
            dt = t_stop - t
        if has_sources:
            _apply_sources(q0, q1, q2, tp, n_layer, 0.5 * dt, eps, d, solid_capacity, drag,
                           heat, energy, method, ergun_a, ergun_b, gamma, r_gas, k_gas, False)
            bad, _ = _primitives(q0, q1, q2, r, u, p, n, n_layer, eps, gamma, 0, n_layer)
            if bad >= 0:
                return STATUS_NONPHYSICAL, steps, t, bad, chokes
            _fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res)

        # reconstruction: face values of cells -1 .. n (ghosted 1 .. n+2)
        half = 0.5 * dt / dx
        for k in range(1, n + 3):
            dr = du = dpp = 0.0
            if order == 2 and not (has_jump and (k == n_layer + 1 or k == n_layer + 2)):
                # first order in the two cells touching the porosity jump
                dr = limited_slope(limiter, r[k] - r[k - 1], r[k + 1] - r[k])
                du = limited_slope(limiter, u[k] - u[k - 1], u[k + 1] - u[k])
                dpp = limited_slope(limiter, p[k] - p[k - 1], p[k + 1] - p[k])
            if dr == 0.0 and du == 0.0 and dpp == 0.0:
                # the Hancock half-step of a flat cell is the identity
                rlf[k], ulf[k], plf[k] = r[k], u[k], p[k]
                rrf[k], urf[k], prf[k] = r[k], u[k], p[k]
                continue
            a0, a1, a2, b0, b1, b2 = hancock_predictor(r[k], u[k], p[k], dr, du, dpp, half, gamma)
            if a0 <= 0.0 or a2 <= 0.0 or b0 <= 0.0 or b2 <= 0.0:
                # positivity fallback: first order in this cell
                a0, a1, a2, b0, b1, b2 = r[k], u[k], p[k], r[k], u[k], p[k]
            rlf[k], ulf[k], plf[k] = a0, a1, a2
            rrf[k], urf[k], prf[k] = b0, b1, b2

        # superficial fluxes; face f lies between cells f-1 and f
        for f in range(n + 1):
            kl = f + NG - 1
            kr = f + NG
            phi = eps if min(f, n - 1) < n_layer else 1.0   # boundary faces: their cell's phi
            if has_jump and f == n_layer:
                continue
            a0, a1, a2 = riemann_flux(flux, rrf[kl], urf[kl], prf[kl],
                                      rlf[kr], ulf[kr], plf[kr], gamma)
            f0[f] = phi * a0
            f1[f] = phi * a1
            f2[f] = phi * a2
        j0 = j1 = j2 = 0.0   # flux seen from the gas side of the jump
        if has_jump:
            kl = n_layer + NG - 1
            kr = n_layer + NG
            if interface == NAIVE:
                status, a0, a1, a2, j0, j1, j2 = naive_fluxes(
                    flux, rrf[kl], urf[kl], prf[kl], eps, rlf[kr], ulf[kr], plf[kr], 1.0, gamma)
            else:
                status, a0, a1, a2, j0, j1, j2 = well_balanced_fluxes(
                    rrf[kl], urf[kl], prf[kl], eps, rlf[kr], ulf[kr], plf[kr], 1.0, gamma)
            if status == 2:
                return STATUS_JUMP_UNSUPPORTED, steps, t, n_layer, chokes
            chokes += status
            f0[n_layer] = a0
            f1[n_layer] = a1
            f2[n_layer] = a2

        c = dt / dx
        for i in range(n):
            if has_jump and i == n_layer:
                g0, g1, g2 = j0, j1, j2
            else:
                g0, g1, g2 = f0[i], f1[i], f2[i]
            q0[i] -= c * (f0[i + 1] - g0)
            q1[i] -= c * (f1[i + 1] - g1)
            q2[i] -= c * (f2[i + 1] - g2)

        if has_sources:
            _apply_sources(q0, q1, q2, tp, n_layer, 0.5 * dt, eps, d, solid_capacity, drag,
                           heat, energy, method, ergun_a, ergun_b, gamma, r_gas, k_gas, True)
        t = t_stop if last else t + dt
        steps += 1
    return STATUS_OK, steps, t, -1, chokes
