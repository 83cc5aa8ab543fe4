"""The compiled time loop: finite volumes, Strang-split sources, probe sampling.

Cells ``n_gap .. n_gap+n_layer-1`` are porous (phi = eps), the rest pure gas
(phi = 1); cell 0 touches the left boundary (the end-wall).  With ``n_gap = 0``
(the paper's layer on the end-wall) there is one porosity jump, at face
``n_layer``, and the loop runs exactly the operations it ran before the gap
existed; with a gap there are two, the near face ``n_gap`` (gas -> porous) and
the far face ``n_gap + n_layer`` (porous -> gas), both given the well-balanced
jump solver.  The conserved variables are
superficial (per unit mixture volume): q0 = phi rho, q1 = phi rho u,
q2 = phi rho E.  One call of :func:`advance` runs the whole simulation; no
Python runs per step.

Two exact economies keep the loop cheap.  Cells beyond the first disturbance
that still hold the uniform far state are not updated: their flux difference
is exactly zero, so the result is bit-for-bit the same.  And the trailing
source half-step of one step is merged with the leading half-step of the next
(S(a) S(b) = S(a + b) to the splitting order), except where a probe sample
or the end of the run needs the synchronised state.

The steps this loop shares with the deformable one (primitives, ghost cells,
face states, fluxes, probe and field records) are the narrow kernels of
:mod:`~shockbed.numerics.finite_volume`.
"""

import math

import numpy as np

from ._jit import inline_kernel, kernel
from .porosity_jump import NAIVE, naive_fluxes, well_balanced_fluxes
from .finite_volume import (BC_TRANSMISSIVE, NG, STATUS_JUMP_UNSUPPORTED, STATUS_MAX_STEPS,
                            STATUS_NONPHYSICAL, STATUS_OK, disturbed_extent, face_fluxes,
                            face_states, field_values, fill_ghosts, interpolate, primitives,
                            probe_values, sample_due, sample_fraction, sample_probes)
from .sources import (DRAG_NONE, ENERGY_PAPER, HEAT_ISOTHERMAL, HEAT_NONE, SOURCES_EXPLICIT,
                      drag_factors, drag_rates, drag_step, drag_velocity,
                      equilibrium_temperature, exchange_temperatures, heat_conductance,
                      log_viscosity_law)

TIME_HANCOCK = 0   # MUSCL-Hancock predictor-corrector (one flux evaluation per step)
TIME_SSPRK2 = 1    # MUSCL + two-stage SSP Runge-Kutta (Heun), two flux evaluations
TIME_CODES = {"hancock": TIME_HANCOCK, "ssprk2": TIME_SSPRK2}


@inline_kernel
def _drag_half_step(u, m, alpha, beta, dt, decay, reach, method, energy):
    """One drag half-step of length ``dt``: the new velocity and the drag work.

    The work is what the printed energy source ([4]-[5]) moves from the solid
    to the gas, -F.V; 0 with the consistent source.
    """
    if method == SOURCES_EXPLICIT:
        u_new = drag_velocity(u, alpha, beta, dt, method)
    else:
        u_new = drag_step(u, beta, decay, reach)
    work = 0.5 * m * (u * u - u_new * u_new) if energy == ENERGY_PAPER else 0.0
    return u_new, work


@kernel
def _apply_sources(q0, q1, q2, tp, n_gap, n_layer, h, eps, d, solid_capacity, drag, heat,
                   energy, method, ergun_a, ergun_b, gamma, r_gas, k_gas, nusselt, visc):
    """Source step of length h in every porous cell: drag(h/2) heat(h) drag(h/2).

    The symmetric composition is second order in h, so that consecutive steps
    can be merged.  Density, viscosity and the drag rates are frozen over the
    step (evaluated once), so the two exact drag half-steps share one
    exponential.  The isothermal level replaces the heat step by the
    equilibrium projection (a projection composes with itself, so merging
    stays exact).  ``visc`` is the gas's viscosity law (law code, ln mu_ref,
    T_ref, exponent, Sutherland S).
    """
    cv = r_gas / (gamma - 1.0)
    cp = cv + r_gas
    half = 0.5 * h
    # alpha scales as mu / rho (eq. [7]); beta does not depend on the state
    alpha_unit, beta = drag_rates(1.0, 1.0, eps, d, drag, ergun_a, ergun_b)
    alpha = 0.0
    decay, reach = 1.0, 0.0
    for i in range(n_gap, n_gap + n_layer):
        m = q0[i]
        rho = m / eps
        u = q1[i] / m
        log_mu = log_viscosity_law((q2[i] / m - 0.5 * u * u) / cv, visc[0], visc[1], visc[2],
                                   visc[3], visc[4])
        if drag != DRAG_NONE:
            alpha = alpha_unit * math.exp(log_mu) / rho
            if method != SOURCES_EXPLICIT:
                decay, reach = drag_factors(alpha, half)
            u, work = _drag_half_step(u, m, alpha, beta, half, decay, reach, method, energy)
            q2[i] += work
            tp[i] -= work / solid_capacity
        if heat != HEAT_NONE:
            temp = (q2[i] / m - 0.5 * u * u) / cv
            cg = m * cv
            if heat == HEAT_ISOTHERMAL:
                t_new = equilibrium_temperature(temp, tp[i], cg, solid_capacity)
                tp[i] = t_new
            else:
                k = heat_conductance(rho, u, log_mu, eps, d, cp, k_gas, nusselt)
                t_new, tp[i] = exchange_temperatures(temp, tp[i], cg, solid_capacity, k, h,
                                                     method)
            q2[i] += cg * (t_new - temp)
        if drag != DRAG_NONE:
            u, work = _drag_half_step(u, m, alpha, beta, half, decay, reach, method, energy)
            q2[i] += work
            tp[i] -= work / solid_capacity
            q1[i] = m * u


@kernel
def _update(d0, d1, d2, s0, s1, s2, f0, f1, f2, j0, j1, j2, k0, k1, k2, c, m, n_near, n_far,
            n):
    """d = s - c (F_right - F_left) for cells 0 .. m-1 (d and s may be the same arrays).

    Cell ``n_far`` takes the far jump's flux seen from its side (j), cell
    ``n_near`` the near jump's (k; -1: no near jump, the layer on the wall).
    """
    has_jump = 0 < n_far < n
    for i in range(m):
        if has_jump and i == n_far:
            g0, g1, g2 = j0, j1, j2
        elif i == n_near:
            g0, g1, g2 = k0, k1, k2
        else:
            g0, g1, g2 = f0[i], f1[i], f2[i]
        d0[i] = s0[i] - c * (f0[i + 1] - g0)
        d1[i] = s1[i] - c * (f1[i + 1] - g1)
        d2[i] = s2[i] - c * (f2[i + 1] - g2)


@kernel
def _primitives(q0, q1, q2, r, u, p, n, n_gap, n_layer, eps, gamma, lo, hi):
    """:func:`~.finite_volume.primitives` of cells lo..hi-1 with the layer anywhere.

    With ``n_gap = 0`` it is the shared kernel's call itself (the paper's
    operations); with a gap the three regions of constant porosity (gap,
    layer, gas beyond) are converted one after the other, cell by cell the
    same arithmetic.  Returns (first bad cell or -1, largest signal speed).
    """
    if n_gap == 0:
        return primitives(q0, q1, q2, r, u, p, n, n_layer, eps, gamma, lo, hi)
    end = n_gap + n_layer
    # np.int64(0), not 0: a literal argument compiles a kernel of its own
    no_layer = np.int64(0)
    bad, s_gap = primitives(q0, q1, q2, r, u, p, n, no_layer, eps, gamma, lo, min(hi, n_gap))
    if bad >= 0:
        return bad, s_gap
    # n_layer = n: every cell of the range is porous
    bad, s_bed = primitives(q0, q1, q2, r, u, p, n, n, eps, gamma, max(lo, n_gap),
                            min(hi, end))
    if bad >= 0:
        return bad, max(s_gap, s_bed)
    bad, s_top = primitives(q0, q1, q2, r, u, p, n, no_layer, eps, gamma, max(lo, end), hi)
    return bad, max(s_gap, max(s_bed, s_top))


@kernel
def _flatten(r, u, p, rlf, ulf, plf, rrf, urf, prf, k):
    """First-order face values of ghosted cell k (a cell touching a porosity jump)."""
    rlf[k], ulf[k], plf[k] = r[k], u[k], p[k]
    rrf[k], urf[k], prf[k] = r[k], u[k], p[k]


@kernel
def _face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, k_hi, order, limiter, half, gamma,
                 jump_cell, near_cell):
    """:func:`~.finite_volume.face_states`, and first order next to the near jump too.

    ``near_cell`` is the ghosted gas cell below the near face (-1: no near
    jump); it and the porous cell above it keep their cell values, as the two
    cells at the far jump do inside the shared kernel.
    """
    face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, k_hi, order, limiter, half, gamma,
                jump_cell)
    if near_cell >= 1:
        for k in range(near_cell, min(near_cell + 2, k_hi)):
            _flatten(r, u, p, rlf, ulf, plf, rrf, urf, prf, k)


@kernel
def _jump_flux(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, f, phl, phr, flux, interface, gamma):
    """The jump solver at face f (porosity ``phl`` left, ``phr`` right).

    Stores the flux seen from the left cell in f0..f2[f]; returns (status,
    the flux seen from the right cell).
    """
    kl = f + NG - 1
    if interface == NAIVE:
        status, a0, a1, a2, j0, j1, j2 = naive_fluxes(
            flux, rrf[kl], urf[kl], prf[kl], phl, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], phr,
            gamma)
    else:
        status, a0, a1, a2, j0, j1, j2 = well_balanced_fluxes(
            rrf[kl], urf[kl], prf[kl], phl, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], phr, gamma)
    f0[f] = a0
    f1[f] = a1
    f2[f] = a2
    return status, j0, j1, j2


@kernel
def _face_fluxes(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, f_hi, n, n_gap, n_layer, eps, flux,
                 interface, gamma):
    """Superficial fluxes of faces 0 .. f_hi-1 with the layer anywhere.

    With ``n_gap = 0`` it is :func:`~.finite_volume.face_fluxes` itself.  With
    a gap: the plain flux everywhere (phi = 1), times eps on the layer's
    inner faces, and the jump solver at the near face ``n_gap`` (gas ->
    porous) and the far face ``n_gap + n_layer`` (porous -> gas; the layer
    never reaches the far boundary).

    Returns
    -------
    tuple
        (status, the face of an unsupported jump, far jump's flux seen from its
        gas side (3), near jump's flux seen from the layer side (3)); status 2
        if either jump is unsupported, else 1 if a jump choked.
    """
    # one call for both cases (with a gap, the plain flux: no porous face, no jump), so
    # that the kernel compiles for one signature (a literal 0 would be a second)
    layer = n_layer if n_gap == 0 else 0
    status, j0, j1, j2 = face_fluxes(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, f_hi, n, layer,
                                     eps, flux, interface, gamma)
    if n_gap == 0:
        return status, n_layer, j0, j1, j2, 0.0, 0.0, 0.0
    end = n_gap + n_layer
    for f in range(n_gap + 1, min(end, f_hi)):
        f0[f] *= eps
        f1[f] *= eps
        f2[f] *= eps
    status, k0, k1, k2 = 0, 0.0, 0.0, 0.0
    if n_gap < f_hi:
        status, k0, k1, k2 = _jump_flux(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, n_gap, 1.0,
                                        eps, flux, interface, gamma)
    bad_face = n_gap
    j0, j1, j2 = 0.0, 0.0, 0.0
    if end < f_hi:
        far, j0, j1, j2 = _jump_flux(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, end, eps, 1.0,
                                     flux, interface, gamma)
        if far == 2 and status != 2:
            bad_face = end
        status = 2 if (status == 2 or far == 2) else max(status, far)
    return status, bad_face, j0, j1, j2, k0, k1, k2


@kernel
def advance(q0, q1, q2, tp, n_gap, n_layer, dx, t_stop, cfl, gamma, r_gas, k_gas, visc,
            flux, order, limiter, interface, time_integration,
            eps, d, solid_capacity, drag, heat, energy, method, ergun_a, ergun_b,
            bc_left, bc_right, rho_res, p_res,
            probe_cell, probe_weight, sample_t0, sample_dt, samples,
            field_stride, field_t0, field_dt, field, max_steps, skip_uniform, nusselt):
    """Advance the state from t = 0 to ``t_stop`` in place.

    Parameters
    ----------
    q0, q1, q2 : ndarray
        Superficial conserved variables (n cells), updated in place.
    tp : ndarray
        Solid temperature (meaningful in the porous cells).
    n_gap, n_layer : int
        Gas cells between the left boundary and the layer (0: the layer on
        the wall) and porous cells (``n_gap .. n_gap+n_layer-1``); with a gap
        the layer ends before the right boundary.
    dx, t_stop, cfl : float
        Cell size (m), end time (s), Courant number.
    gamma, r_gas, k_gas : float
        Gas properties.
    visc : tuple
        Viscosity law (law code, ln mu_ref, T_ref, exponent, Sutherland S), as
        :meth:`shockbed.gas.GasProperties.kernel_viscosity` gives it.
    flux, order, limiter, interface, time_integration : int
        Scheme codes (see ``fluxes``, ``reconstruction``, ``porosity_jump``,
        TIME_*); ``order`` is 1 (Godunov) or 2 (MUSCL).
    eps, d, solid_capacity : float
        Porosity, particle diameter (m), solid heat capacity per mixture volume
        (1 - eps) rho_p solid_cp (J/m^3/K; solid_cp the solid's specific heat).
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
    skip_uniform : bool
        Skip the cells that still hold the uniform far state (exact; off only
        to test that it is).
    nusselt : int
        Nusselt floor of the Colburn heat exchange (``sources.NUSSELT_*``).

    Returns
    -------
    tuple
        (status, steps, t, bad_cell, jump_chokes): status is one of STATUS_*,
        ``bad_cell`` the first cell with a non-physical state (the face of
        an unsupported jump; -1 if none), and
        ``jump_chokes`` the number of steps in which a jump choked.
    """
    n = q0.shape[0]
    ng = n + 2 * NG
    r = np.empty(ng)
    u = np.empty(ng)
    p = np.empty(ng)
    # face values of every (ghosted) cell
    rlf = np.empty(ng)
    ulf = np.empty(ng)
    plf = np.empty(ng)
    rrf = np.empty(ng)
    urf = np.empty(ng)
    prf = np.empty(ng)
    f0 = np.empty(n + 1)
    f1 = np.empty(n + 1)
    f2 = np.empty(n + 1)
    rk = time_integration == TIME_SSPRK2
    w0 = np.empty(n if rk else 0)
    w1 = np.empty(n if rk else 0)
    w2 = np.empty(n if rk else 0)
    n_far = n_gap + n_layer          # the far face (the layer's surface if n_gap = 0)
    jump_cell = n_far + NG - 1 if 0 < n_far < n else -10
    near_cell = n_gap + NG - 1 if n_gap > 0 else -1
    n_near = n_gap if n_gap > 0 else -1
    has_sources = n_layer > 0 and (drag != DRAG_NONE or heat != HEAT_NONE)
    n_probes = probe_cell.shape[0]
    n_samples = samples.shape[2]
    prev = np.zeros((n_probes, 3))
    now = np.zeros((n_probes, 3))
    n_field_t = field.shape[0]
    n_field_x = field.shape[1] if n_field_t > 0 else 0
    field_prev = np.zeros(n_field_x)
    field_now = np.zeros(n_field_x)

    # the uniform far state and the extent of the disturbance
    bad, _ = _primitives(q0, q1, q2, r, u, p, n, n_gap, n_layer, eps, gamma, 0, n)
    if bad >= 0:
        return STATUS_NONPHYSICAL, 0, 0.0, bad, 0
    s_far = abs(u[NG + n - 1]) + math.sqrt(gamma * p[NG + n - 1] / r[NG + n - 1])
    far0, far1, far2 = q0[n - 1], q1[n - 1], q2[n - 1]
    skipping = skip_uniform and bc_right == BC_TRANSMISSIVE
    extent = disturbed_extent(q0, q1, q2, n, far0, far1, far2) if skipping else n
    widen = 4   # cells a step can disturb: two per flux evaluation

    t = 0.0
    t_prev = 0.0
    steps = 0
    chokes = 0
    next_sample = 0
    next_field = 0
    pending = 0.0    # source time owed from the last step's trailing half
    while True:
        m = min(n, extent + widen)
        hi = min(n, m + 2)
        bad, smax = _primitives(q0, q1, q2, r, u, p, n, n_gap, n_layer, eps, gamma, 0, hi)
        if bad >= 0:
            return STATUS_NONPHYSICAL, steps, t, bad, chokes
        if hi < n:
            smax = max(smax, s_far)   # so dt is the one of the full domain
        dt = cfl * dx / smax
        last = t + dt >= t_stop
        if last:
            dt = t_stop - t
        # the state must be synchronised now if a sample is due now or within the
        # coming step (its start is the left end of the interpolation)
        t_next = t + dt
        due = (t >= t_stop
               or sample_due(next_sample, n_samples, sample_t0, sample_dt, t_next)
               or sample_due(next_field, n_field_t, field_t0, field_dt, t_next))
        if due and pending > 0.0:
            _apply_sources(q0, q1, q2, tp, n_gap, n_layer, pending, eps, d, solid_capacity, drag,
                           heat, energy, method, ergun_a, ergun_b, gamma, r_gas, k_gas, nusselt,
                           visc)
            pending = 0.0
            bad, _ = _primitives(q0, q1, q2, r, u, p, n, n_gap, n_layer, eps, gamma, n_gap,
                                 n_far)
            if bad >= 0:
                return STATUS_NONPHYSICAL, steps, t, bad, chokes
        fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res)
        # probes and field at the sample times passed during the last step
        while sample_due(next_sample, n_samples, sample_t0, sample_dt, t):
            frac = sample_fraction(next_sample, sample_t0, sample_dt, t_prev, t)
            sample_probes(samples, next_sample, probe_cell, probe_weight, r, u, p, r_gas, frac,
                          prev, now)
            next_sample += 1
        while sample_due(next_field, n_field_t, field_t0, field_dt, t):
            frac = sample_fraction(next_field, field_t0, field_dt, t_prev, t)
            field_values(field_now, p, field_stride)
            interpolate(field[next_field], field_prev, field_now, frac)
            next_field += 1
        if t >= t_stop:
            break
        if steps >= max_steps:
            return STATUS_MAX_STEPS, steps, t, -1, chokes
        probe_values(prev, probe_cell, probe_weight, r, u, p, r_gas)
        field_values(field_prev, p, field_stride)
        t_prev = t

        if has_sources:
            _apply_sources(q0, q1, q2, tp, n_gap, n_layer, pending + 0.5 * dt, eps, d,
                           solid_capacity, drag, heat, energy, method, ergun_a, ergun_b, gamma,
                           r_gas, k_gas, nusselt, visc)
            bad, _ = _primitives(q0, q1, q2, r, u, p, n, n_gap, n_layer, eps, gamma, n_gap,
                                 n_far)
            if bad >= 0:
                return STATUS_NONPHYSICAL, steps, t, bad, chokes
            fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res)

        c = dt / dx
        if rk:
            # stage 1: w = q + dt L(q)
            _face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, m + 3, order, limiter, 0.0,
                         gamma, jump_cell, near_cell)
            status, bad_face, j0, j1, j2, k0, k1, k2 = _face_fluxes(
                rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, m + 1, n, n_gap, n_layer, eps, flux,
                interface, gamma)
            if status == 2:
                return STATUS_JUMP_UNSUPPORTED, steps, t, bad_face, chokes
            _update(w0, w1, w2, q0, q1, q2, f0, f1, f2, j0, j1, j2, k0, k1, k2, c, m, n_near,
                    n_far, n)
            # a loop, not a slice copy: the copy's shape check compiles an error message
            for i in range(m, n):
                w0[i] = q0[i]
                w1[i] = q1[i]
                w2[i] = q2[i]
            bad, _ = _primitives(w0, w1, w2, r, u, p, n, n_gap, n_layer, eps, gamma, 0, hi)
            if bad >= 0:
                return STATUS_NONPHYSICAL, steps, t, bad, chokes
            fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res)
            # stage 2: q = (q + w + dt L(w)) / 2
            _face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, m + 3, order, limiter, 0.0,
                         gamma, jump_cell, near_cell)
            status, bad_face, j0, j1, j2, k0, k1, k2 = _face_fluxes(
                rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, m + 1, n, n_gap, n_layer, eps, flux,
                interface, gamma)
            _update(w0, w1, w2, w0, w1, w2, f0, f1, f2, j0, j1, j2, k0, k1, k2, c, m, n_near,
                    n_far, n)
            for i in range(m):
                q0[i] = 0.5 * (q0[i] + w0[i])
                q1[i] = 0.5 * (q1[i] + w1[i])
                q2[i] = 0.5 * (q2[i] + w2[i])
        else:
            _face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, m + 3, order, limiter,
                         0.5 * c, gamma, jump_cell, near_cell)
            status, bad_face, j0, j1, j2, k0, k1, k2 = _face_fluxes(
                rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, m + 1, n, n_gap, n_layer, eps, flux,
                interface, gamma)
            _update(q0, q1, q2, q0, q1, q2, f0, f1, f2, j0, j1, j2, k0, k1, k2, c, m, n_near,
                    n_far, n)
        if status == 2:
            return STATUS_JUMP_UNSUPPORTED, steps, t, bad_face, chokes
        chokes += status
        if skipping:
            extent = disturbed_extent(q0, q1, q2, m, far0, far1, far2)
        pending = 0.5 * dt if has_sources else 0.0
        t = t_stop if last else t + dt
        steps += 1
    return STATUS_OK, steps, t, -1, chokes
