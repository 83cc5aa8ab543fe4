"""The compiled loop of the deformable-skeleton level: gas in a moving porous skeleton.

This is the paper's general model of section 3.1 without its assumptions 9-10:
the grains move and the skeleton carries an intergranular stress sigma(phi).

Equations (x up from the end-wall; phi = 1 - eps the solid volume fraction;
grains incompressible of density rho_p; K the drag coefficient, w = u - v)::

    (eps rho)_t   + (eps rho u)_x                 = 0
    (eps rho u)_t + (eps (rho u^2 + p))_x         =  p eps_x - K w
    phi_t         + (phi v)_x                     = 0
    (rho_p phi v)_t + (rho_p phi v^2 + phi p + sigma)_x = -p eps_x + K w
    E_t + (eps u (rho E_g + p) + v (E_s + phi p + sigma))_x = 0
    (rho_p c_p phi T_p)_t + (rho_p c_p phi v T_p)_x = -Q + compaction heat

with E = eps rho E_g + E_s the mixture energy (gas total energy plus the
grains' kinetic and elastic energy E_s = rho_p phi (v^2/2 + e_s(phi)),
de_s/dphi = sigma / (rho_p phi^2)) and Q the heat the gas receives.  The
gas-pressure force on the grains is -phi p_x = -(phi p)_x + p phi_x; its
non-conservative part and the gas's p eps_x are equal and opposite.  The drag
dissipation K w^2 heats the gas (the interface moves with the grains, as in
Baer & Nunziato 1986); with v = 0 this is the rigid level's "consistent"
energy.  Mixture momentum and E + solid thermal energy are conserved.

Discretisation (finite volumes on a fixed grid, cells 0..n_solid-1 carry
grains; cell 0 touches the end-wall):

- gas: the rigid level's MUSCL-Hancock/HLLC machinery, with the face
  porosity eps_f = 1 - phi_f taken from the grains' face values; the
  Hancock predictor carries the moving-porosity terms.  The momentum update
  of cell i is written -c [eps_+ (F_+ - p_i) - eps_- (F_- - p_i)]: this is
  the flux difference plus p_i (eps_+ - eps_-), and it is exactly zero for
  gas at rest at uniform pressure, whatever the porosity (Abgrall's
  condition at rest).
- grains: MUSCL-Hancock on (phi, v) and a local Lax-Friedrichs flux of
  (phi, rho_p phi v, E_s) with the intergranular stress; the gas-pressure
  force enters as -c [phi_+ (p_+ - p_i) - phi_- (p_- - p_i)] with the same
  face pressures p_f for both cells of a face, so that the gas's and the
  grains' p eps_x terms cancel in the sum (eps_f + phi_f = 1): mixture
  momentum and energy are flux differences.
- the layer surface (face n_solid, when gas lies above): the rigid level's
  well-balanced jump solver between the top cell's porosity and 1.  Grains
  do not cross it: it is a free surface while the top grains move down (no
  stress) and a wall if they move up (counted: ``lid_contacts``).
- the grains' mechanical energy: what the stress flux and the gas-pressure
  work should have given a cell minus what its new (phi, v) hold (the heat
  of inelastic compaction and of the scheme's dissipation) moves from E to
  the grains' thermal energy.
- the grains may be sub-cycled inside one gas step (their own CFL, with the
  compression wave's speed even where the packing is loose, the gas
  pressure frozen); the gas then sees the time-averaged face porosity,
  which keeps the conservation exact.
- drag and heat exchange: Strang-split exact relaxations with frozen
  coefficients (``sources``), on the relative velocity.

Stress law (``stress``): zero at or looser than the initial packing phi0,
sigma = rho_p c_s^2 (phi - phi0) (phi_max - phi0) / (phi_max - phi) when
compressed, so sigma'(phi0) = rho_p c_s^2 and sigma diverges at phi_max;
c_s is the dry-skeleton wave speed (the kernels' argument ``wave_speed``).

The steps this loop shares with the rigid one (gas primitives, ghost cells,
face states, fluxes, the far-state test, probe and field records) are the
narrow kernels of :mod:`~shockbed.numerics.finite_volume`.
"""

import math

import numpy as np

from ._jit import inline_kernel, kernel
from .porosity_jump import well_balanced_fluxes
from .reconstruction import limited_slope
from .sources import (DRAG_NONE, HEAT_ISOTHERMAL, HEAT_NONE, SOURCES_EXACT, drag_factors,
                      drag_rates, drag_step, equilibrium_temperature, exchange_temperatures,
                      heat_conductance, log_viscosity_law)
from .finite_volume import (BC_TRANSMISSIVE, BC_WALL, NG, STATUS_JUMP_UNSUPPORTED,
                            STATUS_MAX_STEPS, STATUS_NONPHYSICAL, STATUS_OK, disturbed_extent,
                            face_fluxes, face_states, field_values, fill_ghosts, interpolate,
                            primitives, probe_values, sample_due, sample_fraction, sample_probes)

STATUS_PACKING = 4   # phi left (0, phi_max): eps left (0, 1) or packed beyond the law's limit


# -- the stress law -----------------------------------------------------------------------

@inline_kernel
def stress(phi, phi0, phi_max, modulus):
    """Intergranular stress sigma(phi) in Pa; ``modulus`` = rho_p c_s^2."""
    x = phi - phi0
    return modulus * x * (phi_max - phi0) / (phi_max - phi) if x > 0.0 else 0.0


@inline_kernel
def stress_slope(phi, phi0, phi_max, modulus):
    """d sigma / d phi (0 when loose); rho_p c_s^2 at phi0 on the compressed side."""
    r = (phi_max - phi0) / (phi_max - phi)
    return modulus * r * r if phi > phi0 else 0.0


@inline_kernel
def elastic_energy(phi, phi0, phi_max, modulus):
    """Elastic energy per mixture volume, rho_p phi e_s(phi), in J/m^3.

    e_s = int_phi0^phi sigma / (rho_p phi'^2) dphi' in closed form, written
    with log1p so that the O(x^2) result of O(x) terms keeps its digits.
    """
    x = phi - phi0
    if x <= 0.0:
        return 0.0
    span = phi_max - phi0
    c = span / (phi_max * phi_max)
    f = c * (math.log1p(x / phi0) - math.log1p(-x / span)) - x / (phi_max * phi)
    return modulus * span * f * phi


@inline_kernel
def skeleton_speed(phi, phi0, phi_max, wave_speed):
    """Small-strain wave speed of the dry skeleton sqrt(sigma'/rho_p) at phi."""
    return wave_speed * (phi_max - phi0) / (phi_max - phi) if phi > phi0 else 0.0


@inline_kernel
def signal_speed(phi, phi0, phi_max, wave_speed):
    """Grain signal speed for the time step: the compression wave's.

    A loose packing has no wave of its own, but one step can compress it; a
    speed of 0 there would let the first compression run at the gas's time
    step with a stiff skeleton (unstable).
    """
    return wave_speed * (phi_max - phi0) / (phi_max - max(phi, phi0))


# -- primitives -----------------------------------------------------------------------------

@kernel
def _layer_primitives(q0, q1, q2, s0, s1, s2, r, u, p, ph, vs, sg, tps, n_solid, gamma,
                      rho_p, solid_cp, phi0, phi_max, modulus, wave_speed):
    """Gas and grain primitives of the grain-carrying cells.

    Returns (status, bad cell, gas signal speed, grain signal speed).
    """
    s_gas = 0.0
    s_solid = 0.0
    for i in range(n_solid):
        phi = s0[i]
        if not (phi > 0.0 and phi < phi_max):
            return STATUS_PACKING, i, s_gas, s_solid
        eps = 1.0 - phi
        m_s = rho_p * phi
        v = s1[i] / m_s
        vel = q1[i] / q0[i]
        eint = q2[i] - 0.5 * s1[i] * v - elastic_energy(phi, phi0, phi_max, modulus) \
            - 0.5 * q1[i] * vel
        inv = 1.0 / eps      # explicit, so that the driver can reproduce p to the bit
        rho = q0[i] * inv
        pres = (gamma - 1.0) * eint * inv
        if not (rho > 0.0 and pres > 0.0 and math.isfinite(vel) and math.isfinite(v)):
            return STATUS_NONPHYSICAL, i, s_gas, s_solid
        k = i + NG
        r[k] = rho
        u[k] = vel
        p[k] = pres
        ph[k] = phi
        vs[k] = v
        sg[k] = stress(phi, phi0, phi_max, modulus)
        tps[k] = s2[i] / (m_s * solid_cp)
        s_gas = max(s_gas, abs(vel) + math.sqrt(gamma * pres / rho))
        s_solid = max(s_solid, abs(v) + signal_speed(phi, phi0, phi_max, wave_speed))
    return STATUS_OK, -1, s_gas, s_solid


@kernel
def _grain_primitives(s0, s1, s2, ph, vs, sg, tps, n_solid, rho_p, solid_cp, phi0, phi_max,
                      modulus, wave_speed):
    """Grain primitives only (between sub-cycles). Returns (status, bad cell, speed)."""
    s_solid = 0.0
    for i in range(n_solid):
        phi = s0[i]
        if not (phi > 0.0 and phi < phi_max):
            return STATUS_PACKING, i, s_solid
        m_s = rho_p * phi
        v = s1[i] / m_s
        if not math.isfinite(v):
            return STATUS_NONPHYSICAL, i, s_solid
        k = i + NG
        ph[k] = phi
        vs[k] = v
        sg[k] = stress(phi, phi0, phi_max, modulus)
        tps[k] = s2[i] / (m_s * solid_cp)
        s_solid = max(s_solid, abs(v) + signal_speed(phi, phi0, phi_max, wave_speed))
    return STATUS_OK, -1, s_solid


@kernel
def _grain_ghosts(ph, vs, sg, tps, n_solid, top_bc):
    """Ghost grains: a mirror at the end-wall; at the top a mirror (wall) or a copy."""
    for g in range(NG):
        inner = NG + g
        ghost = NG - 1 - g
        ph[ghost], vs[ghost], sg[ghost], tps[ghost] = ph[inner], -vs[inner], sg[inner], tps[inner]
        inner = NG + n_solid - 1 - g
        ghost = NG + n_solid + g
        sign = -1.0 if top_bc == BC_WALL else 1.0
        if top_bc != BC_WALL:
            inner = NG + n_solid - 1
        ph[ghost], vs[ghost], sg[ghost], tps[ghost] = ph[inner], sign * vs[inner], sg[inner], \
            tps[inner]


# -- the grains' part of a step ---------------------------------------------------------------

@kernel
def _grain_slopes(ph, vs, dph, dvs, n_solid, order, limiter, flat_top):
    for i in range(n_solid):
        k = i + NG
        flat = order == 1 or (flat_top and i == n_solid - 1)
        if flat:
            dph[k] = 0.0
            dvs[k] = 0.0
        else:
            dph[k] = limited_slope(limiter, ph[k] - ph[k - 1], ph[k + 1] - ph[k])
            dvs[k] = limited_slope(limiter, vs[k] - vs[k - 1], vs[k + 1] - vs[k])


@kernel
def _gas_nozzle_terms(r, u, p, ph, vs, dph, dvs, rlf, plf, rrf, prf, n_solid, half, gamma,
                      jump_cell):
    """Add the moving-porosity terms to the gas's Hancock predictor in the layer.

    With eps(x, t): rho_t = ... - (rho / eps) D_u eps, p_t = ... - (gamma p /
    eps) D_u eps, D_u eps = phi v_x + (v - u) phi_x.  Zero at rest.  A face
    state that would lose positivity falls back to the cell value.
    """
    for i in range(n_solid):
        k = i + NG
        if k == jump_cell or k == jump_cell + 1:
            continue
        eps = 1.0 - ph[k]
        g = half * (ph[k] * dvs[k] + (vs[k] - u[k]) * dph[k]) / eps
        if g == 0.0:
            continue
        a = rlf[k] - r[k] * g
        b = rrf[k] - r[k] * g
        c = plf[k] - gamma * p[k] * g
        d = prf[k] - gamma * p[k] * g
        if a > 0.0 and b > 0.0 and c > 0.0 and d > 0.0:
            rlf[k] = a
            rrf[k] = b
            plf[k] = c
            prf[k] = d


@kernel
def _wallface_states(rlf, ulf, plf, rrf, urf, prf, n, n_solid, bc_right):
    """Ghost face states at the end-wall (and the far end when grains fill the domain).

    The moving-porosity terms change the face states of the first cell, so
    the ghost's must be its mirror again, or gas would cross the wall.
    """
    rrf[NG - 1], urf[NG - 1], prf[NG - 1] = rlf[NG], -ulf[NG], plf[NG]
    if n_solid == n:
        k = NG + n - 1
        sign = -1.0 if bc_right == BC_WALL else 1.0
        rlf[k + 1], ulf[k + 1], plf[k + 1] = rrf[k], sign * urf[k], prf[k]


@kernel
def _grain_substep(q2, s0, s1, s2, ph, vs, sg, tps, dph, dvs, dpg, pf, pc, n_solid, c, half,
                   rho_p, solid_cp, phi0, phi_max, modulus, wave_speed, top_lid, top_bc,
                   top_force, phf_sum, ef_sum, mf_sum, weight):
    """One grain step of length c dx (c = dt/dx), the gas pressure frozen.

    ``pf`` face pressures of the gas, ``pc`` its cell pressures, ``dpg`` its
    limited pressure slopes; ``top_force`` the jump term of the top cell.
    Adds ``weight`` times the face porosity, the energy flux and the end-wall
    and top momentum fluxes to ``phf_sum``, ``ef_sum`` and ``mf_sum``.
    Returns 1 if the grains pressed on the lid at the top.
    """
    nf = n_solid + 1
    gl0 = np.empty(nf)   # volume flux
    gl1 = np.empty(nf)   # momentum flux (rho_p phi v^2 + sigma)
    gl2 = np.empty(nf)   # mechanical energy flux v (E_s + sigma), gas work excluded
    gl3 = np.empty(nf)   # solid thermal energy flux
    phf = np.empty(nf)
    # face states (Hancock half step, the gas's pressure slope included)
    pl = np.empty(n_solid)
    vl = np.empty(n_solid)
    pr = np.empty(n_solid)
    vr = np.empty(n_solid)
    for i in range(n_solid):
        k = i + NG
        phi, v, dphi, dv = ph[k], vs[k], dph[k], dvs[k]
        cphi = half * (v * dphi + phi * dv)
        cv = half * (v * dv + stress_slope(phi, phi0, phi_max, modulus) * dphi / (rho_p * phi)
                     + dpg[i] / rho_p)
        a = phi - 0.5 * dphi - cphi
        b = phi + 0.5 * dphi - cphi
        if a > 0.0 and b > 0.0 and a < phi_max and b < phi_max:
            pl[i], pr[i] = a, b
            vl[i], vr[i] = v - 0.5 * dv - cv, v + 0.5 * dv - cv
        else:
            pl[i], pr[i] = phi, phi
            vl[i], vr[i] = v, v
    contact = 0
    for f in range(nf):
        if f == 0:
            # end-wall: the mirror image of cell 0's left face
            al, bl = pl[0], -vl[0]
            ar, br = pl[0], vl[0]
            tl, tr = tps[NG], tps[NG]
        elif f == n_solid:
            al, bl = pr[n_solid - 1], vr[n_solid - 1]
            tl, tr = tps[NG + n_solid - 1], tps[NG + n_solid - 1]
            if top_lid:
                ar, br = al, -bl
            elif top_bc == BC_WALL:
                ar, br = al, -bl
            else:
                ar, br = al, bl
        else:
            al, bl = pr[f - 1], vr[f - 1]
            ar, br = pl[f], vl[f]
            tl, tr = tps[NG + f - 1], tps[NG + f]
        sl = stress(al, phi0, phi_max, modulus)
        sr = stress(ar, phi0, phi_max, modulus)
        # the face's own wave speeds (0 when loose, so that grains at rest stay so)
        s = max(abs(bl) + skeleton_speed(al, phi0, phi_max, wave_speed),
                abs(br) + skeleton_speed(ar, phi0, phi_max, wave_speed))
        ml = rho_p * al * bl
        mr = rho_p * ar * br
        el = rho_p * al * 0.5 * bl * bl + elastic_energy(al, phi0, phi_max, modulus)
        er = rho_p * ar * 0.5 * br * br + elastic_energy(ar, phi0, phi_max, modulus)
        g0 = 0.5 * (al * bl + ar * br) - 0.5 * s * (ar - al)
        g1 = 0.5 * (ml * bl + sl + mr * br + sr) - 0.5 * s * (mr - ml)
        g2 = 0.5 * (bl * (el + sl) + br * (er + sr)) - 0.5 * s * (er - el)
        wall = f == 0 or (f == n_solid and (top_lid or top_bc == BC_WALL))
        if wall:
            g0 = 0.0
            g2 = 0.0
            if f == 0:
                g1 = max(g1, 0.0)   # the wall pushes, it does not pull
            elif top_lid:
                if bl > 0.0:
                    contact = 1
                    g1 = max(g1, 0.0)
                else:
                    g1 = 0.0        # the top grains move down: a free surface
            else:
                g1 = max(g1, 0.0)
        gl0[f] = g0
        gl1[f] = g1
        gl2[f] = g2
        gl3[f] = rho_p * solid_cp * g0 * (tl if g0 > 0.0 else tr)
        phf[f] = 0.5 * (al + ar)
    for i in range(n_solid):
        k = i + NG
        old = rho_p * ph[k] * 0.5 * vs[k] * vs[k] + elastic_energy(ph[k], phi0, phi_max, modulus)
        # the gas-pressure force -phi p_x with the face pressures shared by both cells
        lower = phf[i] * (pf[i] - pc[i])
        if top_lid and i == n_solid - 1:
            upper_force = top_force
        else:
            upper_force = -phf[i + 1] * (pf[i + 1] - pc[i])
        push = c * (lower + upper_force)
        s0[i] -= c * (gl0[i + 1] - gl0[i])
        s1[i] -= c * (gl1[i + 1] - gl1[i]) - push
        s2[i] -= c * (gl3[i + 1] - gl3[i])
        # what the grains' mechanical energy should have gained (stress flux and the
        # work of the gas pressure) minus what it did gain: the heat of inelastic
        # compaction and of the scheme's dissipation, given to the grains' thermal energy
        phi = s0[i]
        v = s1[i] / (rho_p * phi)
        new = rho_p * phi * 0.5 * v * v + elastic_energy(phi, phi0, phi_max, modulus)
        heat = -c * (gl2[i + 1] - gl2[i]) + 0.5 * (vs[k] + v) * push - (new - old)
        q2[i] -= heat
        s2[i] += heat
    for f in range(nf):
        phf_sum[f] += weight * phf[f]
        # mechanical energy flux of the grains with the gas-pressure work p_f phi v
        ef_sum[f] += weight * (gl2[f] + pf[f] * gl0[f])
    mf_sum[0] += weight * gl1[0]
    mf_sum[1] += weight * gl1[n_solid]
    return contact


# -- sources ----------------------------------------------------------------------------------

@kernel
def _apply_sources(q0, q1, q2, s0, s1, s2, n_solid, h, d, rho_p, solid_cp, phi0, phi_max,
                   modulus, drag, heat, ergun_a, ergun_b, gamma, r_gas, k_gas, nusselt, visc):
    """Drag(h/2) heat(h) drag(h/2) in every grain-carrying cell, on w = u - v.

    Drag: the gas velocity relaxes towards the grains' (frozen over the
    step) by the exact solution of dw/dt = -(alpha + beta |w|) w with frozen
    coefficients, and the grains receive the opposite momentum (they answer
    it through the stress in the next transport step).  Relaxing both
    phases to their common velocity instead would leave the gas a fraction
    m_g/(m_g + m_s) of its velocity in each step where alpha dt >> 1, even
    for a rigid skeleton (measured: 1e-3 of p5 - p1 in the rigid limit).
    The kinetic energy drag removes stays in the mixture energy, so it
    heats the gas (the rigid level's consistent energy source).  Heat: the
    exact two-temperature relaxation (or the isothermal projection), the
    same amount taken from the solid.
    """
    cv = r_gas / (gamma - 1.0)
    cp = cv + r_gas
    half = 0.5 * h
    for i in range(n_solid):
        phi = s0[i]
        eps = 1.0 - phi
        m_g = q0[i]
        m_s = rho_p * phi
        rho = m_g / eps
        el = elastic_energy(phi, phi0, phi_max, modulus)
        u = q1[i] / m_g
        v = s1[i] / m_s
        temp = (q2[i] - 0.5 * s1[i] * v - el - 0.5 * q1[i] * u) / (m_g * cv)
        log_mu = log_viscosity_law(temp, visc[0], visc[1], visc[2], visc[3], visc[4])
        decay, reach, beta = 1.0, 0.0, 0.0
        if drag != DRAG_NONE:
            alpha, beta = drag_rates(rho, math.exp(log_mu), eps, d, drag, ergun_a, ergun_b)
            decay, reach = drag_factors(alpha, half)
            dm = m_g * (v + drag_step(u - v, beta, decay, reach)) - q1[i]
            q1[i] += dm
            s1[i] -= dm
        if heat != HEAT_NONE:
            u = q1[i] / m_g
            v = s1[i] / m_s
            temp = (q2[i] - 0.5 * s1[i] * v - el - 0.5 * q1[i] * u) / (m_g * cv)
            cg = m_g * cv
            solid_capacity = m_s * solid_cp
            tp = s2[i] / solid_capacity
            if heat == HEAT_ISOTHERMAL:
                t_new = equilibrium_temperature(temp, tp, cg, solid_capacity)
            else:
                k = heat_conductance(rho, u - v, log_mu, eps, d, cp, k_gas, nusselt)
                t_new, _ = exchange_temperatures(temp, tp, cg, solid_capacity, k, h,
                                                 SOURCES_EXACT)
            dq = cg * (t_new - temp)
            q2[i] += dq
            s2[i] -= dq
        if drag != DRAG_NONE:
            u = q1[i] / m_g
            v = s1[i] / m_s
            dm = m_g * (v + drag_step(u - v, beta, decay, reach)) - q1[i]
            q1[i] += dm
            s1[i] -= dm


# -- sampling ---------------------------------------------------------------------------------

@kernel
def _wall_values(out, p, sg, ph):
    """End-wall values of cell 0: total stress T5 = p + sigma, the stress sigma, porosity."""
    out[0] = p[NG] + sg[NG]
    out[1] = sg[NG]
    out[2] = 1.0 - ph[NG]


@kernel
def _porosity_values(out, ph, stride, n_solid):
    """Porosity at the field's cells (:func:`~.finite_volume.field_values`); 1 above the grains."""
    for j in range(out.shape[0]):
        cell = j * stride + stride // 2
        out[j] = 1.0 - ph[NG + cell] if cell < n_solid else 1.0


# -- the loop ---------------------------------------------------------------------------------

@kernel
def advance(q0, q1, q2, s0, s1, s2, n_solid, dx, t_stop, cfl, gamma, r_gas, k_gas, visc,
            flux, order, limiter, d, rho_p, solid_cp, phi0, phi_max, wave_speed,
            drag, heat, ergun_a, ergun_b, nusselt, bc_right, max_sub,
            probe_cell, probe_weight, sample_t0, sample_dt, samples, wall_samples,
            field_stride, field_t0, field_dt, field_p, field_eps, max_steps, skip_uniform,
            impulse):
    """Advance gas and grains from t = 0 to ``t_stop`` in place.

    Parameters
    ----------
    q0, q1, q2 : ndarray
        Gas mass eps rho and momentum eps rho u per mixture volume, and the
        energy: the mixture energy (gas total + grain kinetic + elastic) in
        the grain-carrying cells, the gas total energy above them.
    s0, s1, s2 : ndarray
        Grains (first ``n_solid`` cells): volume fraction phi, momentum
        rho_p phi v, thermal energy rho_p c_p phi T_p.
    n_solid : int
        Cells carrying grains (from the end-wall); the rest is gas.
    dx, t_stop, cfl : float
        Cell size, end time, Courant number of the gas (and of the grains).
    gamma, r_gas, k_gas : float
        Gas properties.
    visc : tuple
        Viscosity law (law code, ln mu_ref, T_ref, exponent, Sutherland S), as
        :meth:`shockbed.gas.GasProperties.kernel_viscosity` gives it.
    flux, order, limiter : int
        Gas flux code (``fluxes``), order 1 or 2, limiter code.
    d, rho_p, solid_cp : float
        Grain diameter (m), density (kg/m^3), heat capacity (J/(kg K)).
    phi0, phi_max, wave_speed : float
        Initial packing, limit packing and dry-skeleton wave speed c_s (m/s) of the law.
    drag, heat, ergun_a, ergun_b, nusselt :
        Source options as in ``sources``.
    bc_right : int
        BC_WALL or BC_TRANSMISSIVE at the far end (the grains' too when
        n_solid = n).
    max_sub : int
        Largest number of grain sub-cycles per gas step.
    probe_cell, probe_weight, sample_t0, sample_dt, samples :
        Gas probes as in ``stepper.advance``; ``wall_samples`` (3, n_samples)
        gets T5 = p + sigma, sigma and the porosity of the end-wall cell.
    field_stride, field_t0, field_dt, field_p, field_eps :
        Pressure and porosity fields (zero-size arrays: off).
    max_steps : int
        Safety limit.
    skip_uniform : bool
        Leave the undisturbed far gas out of the update (exact).
    impulse : ndarray
        (4,): accumulates the time integral of the momentum flux through the
        end-wall and the far end (mixture), the lid force on the grains, and
        the number of grain sub-steps.

    Returns
    -------
    tuple
        (status, steps, t, bad cell, jump chokes, lid contacts).
    """
    n = q0.shape[0]
    ng = n + 2 * NG
    r = np.empty(ng)
    u = np.empty(ng)
    p = np.empty(ng)
    rlf = np.empty(ng)
    ulf = np.empty(ng)
    plf = np.empty(ng)
    rrf = np.empty(ng)
    urf = np.empty(ng)
    prf = np.empty(ng)
    f0 = np.empty(n + 1)
    f1 = np.empty(n + 1)
    f2 = np.empty(n + 1)
    nsg = n_solid + 2 * NG
    ph = np.zeros(nsg)
    vs = np.zeros(nsg)
    sg = np.zeros(nsg)
    tps = np.zeros(nsg)
    dph = np.zeros(nsg)
    dvs = np.zeros(nsg)
    dpg = np.zeros(n_solid)
    pf = np.zeros(n_solid + 1)
    pc = np.zeros(n_solid)
    epsf = np.zeros(n_solid + 1)
    g1 = np.zeros(n_solid + 1)     # momentum flux per open area at the layer's faces
    phf_sum = np.zeros(n_solid + 1)
    ef_sum = np.zeros(n_solid + 1)
    mf_sum = np.zeros(2)
    modulus = rho_p * wave_speed * wave_speed
    has_top = n_solid < n
    top_bc = BC_TRANSMISSIVE if has_top else bc_right
    jump_cell = n_solid + NG - 1 if has_top else -10
    has_sources = drag != DRAG_NONE or heat != HEAT_NONE
    n_probes = probe_cell.shape[0]
    n_samples = samples.shape[2]
    prev = np.zeros((n_probes, 3))
    now = np.zeros((n_probes, 3))
    wprev = np.zeros(3)
    wnow = np.zeros(3)
    n_field_t = field_p.shape[0]
    n_field_x = field_p.shape[1] if n_field_t > 0 else 0
    fprev = np.zeros(n_field_x)
    fnow = np.zeros(n_field_x)
    feprev = np.zeros(n_field_x)
    fenow = np.zeros(n_field_x)

    # far state and the extent of the disturbance (as in the rigid loop)
    bad, _ = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, n_solid, n)
    if bad >= 0:
        return STATUS_NONPHYSICAL, 0, 0.0, bad, 0, 0
    status, bad, _, _ = _layer_primitives(q0, q1, q2, s0, s1, s2, r, u, p, ph, vs, sg, tps,
                                          n_solid, gamma, rho_p, solid_cp, phi0, phi_max,
                                          modulus, wave_speed)
    if status != STATUS_OK:
        return status, 0, 0.0, bad, 0, 0
    s_far = abs(u[NG + n - 1]) + math.sqrt(gamma * p[NG + n - 1] / r[NG + n - 1])
    far0, far1, far2 = q0[n - 1], q1[n - 1], q2[n - 1]
    far_flux = far1 * u[NG + n - 1] + p[NG + n - 1]   # momentum flux of the far gas
    skipping = skip_uniform and bc_right == BC_TRANSMISSIVE and has_top
    extent = disturbed_extent(q0, q1, q2, n, far0, far1, far2) if skipping else n
    extent = max(extent, n_solid)
    widen = 4

    t = 0.0
    t_prev = 0.0
    steps = 0
    chokes = 0
    contacts = 0
    next_sample = 0
    next_field = 0
    while True:
        m = min(n, extent + widen)
        hi = min(n, m + 2)
        bad, s_gas = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, n_solid, hi)
        if bad >= 0:
            return STATUS_NONPHYSICAL, steps, t, bad, chokes, contacts
        status, bad, s_layer, s_solid = _layer_primitives(
            q0, q1, q2, s0, s1, s2, r, u, p, ph, vs, sg, tps, n_solid, gamma, rho_p, solid_cp,
            phi0, phi_max, modulus, wave_speed)
        if status != STATUS_OK:
            return status, steps, t, bad, chokes, contacts
        s_gas = max(s_gas, s_layer)
        if hi < n:
            s_gas = max(s_gas, s_far)
        fill_ghosts(r, u, p, n, BC_WALL, bc_right, 1.0, 1.0)
        # samples passed during the last step
        while sample_due(next_sample, n_samples, sample_t0, sample_dt, t):
            frac = sample_fraction(next_sample, sample_t0, sample_dt, t_prev, t)
            sample_probes(samples, next_sample, probe_cell, probe_weight, r, u, p, r_gas, frac,
                          prev, now)
            _wall_values(wnow, p, sg, ph)
            interpolate(wall_samples[:, next_sample], wprev, wnow, frac)
            next_sample += 1
        while sample_due(next_field, n_field_t, field_t0, field_dt, t):
            frac = sample_fraction(next_field, field_t0, field_dt, t_prev, t)
            field_values(fnow, p, field_stride)
            _porosity_values(fenow, ph, field_stride, n_solid)
            interpolate(field_p[next_field], fprev, fnow, frac)
            interpolate(field_eps[next_field], feprev, fenow, frac)
            next_field += 1
        if t >= t_stop:
            break
        if steps >= max_steps:
            return STATUS_MAX_STEPS, steps, t, -1, chokes, contacts
        probe_values(prev, probe_cell, probe_weight, r, u, p, r_gas)
        _wall_values(wprev, p, sg, ph)
        field_values(fprev, p, field_stride)
        _porosity_values(feprev, ph, field_stride, n_solid)
        t_prev = t

        dt = cfl * dx / s_gas
        last = t + dt >= t_stop
        if last:
            dt = t_stop - t
        n_sub = 1
        if s_solid * dt > cfl * dx:
            n_sub = int(math.ceil(s_solid * dt / (cfl * dx)))
            if n_sub > max_sub:
                n_sub = max_sub
                dt = max_sub * cfl * dx / s_solid
                last = False
        c = dt / dx

        if has_sources:
            _apply_sources(q0, q1, q2, s0, s1, s2, n_solid, 0.5 * dt, d, rho_p, solid_cp, phi0,
                           phi_max, modulus, drag, heat, ergun_a, ergun_b, gamma, r_gas, k_gas,
                           nusselt, visc)
            status, bad, _, _ = _layer_primitives(
                q0, q1, q2, s0, s1, s2, r, u, p, ph, vs, sg, tps, n_solid, gamma, rho_p,
                solid_cp, phi0, phi_max, modulus, wave_speed)
            if status != STATUS_OK:
                return status, steps, t, bad, chokes, contacts
            fill_ghosts(r, u, p, n, BC_WALL, bc_right, 1.0, 1.0)

        # gas face states, then the moving-porosity terms of the predictor
        _grain_ghosts(ph, vs, sg, tps, n_solid, top_bc)
        _grain_slopes(ph, vs, dph, dvs, n_solid, order, limiter, has_top)
        face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, m + 3, order, limiter, 0.5 * c,
                     gamma, jump_cell)
        _gas_nozzle_terms(r, u, p, ph, vs, dph, dvs, rlf, plf, rrf, prf, n_solid, 0.5 * c,
                          gamma, jump_cell)
        _wallface_states(rlf, ulf, plf, rrf, urf, prf, n, n_solid, bc_right)
        for i in range(n_solid):
            k = i + NG
            flat = order == 1 or (has_top and i == n_solid - 1)
            dpg[i] = 0.0 if flat else limited_slope(limiter, p[k] - p[k - 1], p[k + 1] - p[k])
            pc[i] = p[k]
        for f in range(n_solid + 1):
            kl = f + NG - 1
            pf[f] = 0.5 * (prf[kl] + plf[kl + 1])
        # the layer surface: the well-balanced jump between the top cell and the gas
        eps_top = 1.0 - ph[NG + n_solid - 1]
        top_force = 0.0
        top_gas = 0.0
        j0, j1, j2, a0, a1, a2 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
        if has_top:
            kl = n_solid + NG - 1
            jstat, a0, a1, a2, j0, j1, j2 = well_balanced_fluxes(
                rrf[kl], urf[kl], prf[kl], eps_top, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], 1.0,
                gamma)
            if jstat == 2:
                return STATUS_JUMP_UNSUPPORTED, steps, t, n_solid, chokes, contacts
            chokes += jstat
            pt = pc[n_solid - 1]
            # the top cell's momentum flux minus eps p_i; exactly 0 at rest (as the jump
            # solver's own rest branch: a fused a1 - eps pt would leave a1's rounding error)
            at_rest = urf[kl] == 0.0 and ulf[kl + 1] == 0.0 and prf[kl] == plf[kl + 1]
            top_gas = 0.0 if at_rest else a1 - eps_top * pt
            # force of the gas on the top grains: phi_top p_i minus the jump's reaction
            top_force = top_gas - (j1 - pt)
            pf[n_solid] = pt

        # grains, sub-cycled with the gas pressure frozen
        for f in range(n_solid + 1):
            phf_sum[f] = 0.0
            ef_sum[f] = 0.0
        mf_sum[0] = 0.0
        mf_sum[1] = 0.0
        weight = 1.0 / n_sub
        c_sub = c * weight
        for sub in range(n_sub):
            if sub > 0:
                status, bad, _ = _grain_primitives(s0, s1, s2, ph, vs, sg, tps, n_solid, rho_p,
                                                   solid_cp, phi0, phi_max, modulus, wave_speed)
                if status != STATUS_OK:
                    return status, steps, t, bad, chokes, contacts
                _grain_ghosts(ph, vs, sg, tps, n_solid, top_bc)
                _grain_slopes(ph, vs, dph, dvs, n_solid, order, limiter, has_top)
            contacts += _grain_substep(q2, s0, s1, s2, ph, vs, sg, tps, dph, dvs, dpg, pf, pc,
                                       n_solid, c_sub, 0.5 * c_sub, rho_p, solid_cp, phi0,
                                       phi_max, modulus, wave_speed, has_top, top_bc, top_force,
                                       phf_sum, ef_sum, mf_sum, weight)
        impulse[3] += n_sub

        # gas fluxes: plain ones everywhere, weighted by the face porosity in the layer
        face_fluxes(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, m + 1, n, 0, 1.0, flux, 0, gamma)
        top_face = n_solid if has_top else n_solid + 1
        for f in range(min(n_solid + 1, top_face)):
            e = 1.0 - phf_sum[f]
            epsf[f] = e
            g1[f] = f1[f]
            f0[f] *= e
            f1[f] *= e
            f2[f] *= e
        if has_top:
            epsf[n_solid] = eps_top
            f0[n_solid] = a0
            f1[n_solid] = a1
            f2[n_solid] = a2
        # mixture momentum through the end-wall and the far end (wall forces)
        impulse[0] += dt * (f1[0] + mf_sum[0] + phf_sum[0] * pf[0])
        if has_top:
            impulse[1] += dt * (f1[n] if m == n else far_flux)
            impulse[2] += dt * mf_sum[1]
        else:
            impulse[1] += dt * (f1[n] + mf_sum[1] + phf_sum[n] * pf[n])

        for i in range(m):
            lo0, lo1, lo2 = f0[i], f1[i], f2[i]
            if has_top and i == n_solid:
                lo0, lo1, lo2 = j0, j1, j2
            if i < n_solid:
                pi = pc[i]
                q0[i] -= c * (f0[i + 1] - lo0)
                # eps_f (F - p_i): exactly 0 at rest whatever eps_f
                up = top_gas if (has_top and i == n_solid - 1) else epsf[i + 1] * (g1[i + 1] - pi)
                q1[i] -= c * (up - epsf[i] * (g1[i] - pi))
                q2[i] -= c * (f2[i + 1] + ef_sum[i + 1] - lo2 - ef_sum[i])
            else:
                q0[i] -= c * (f0[i + 1] - lo0)
                q1[i] -= c * (f1[i + 1] - lo1)
                q2[i] -= c * (f2[i + 1] - lo2)

        if has_sources:
            _apply_sources(q0, q1, q2, s0, s1, s2, n_solid, 0.5 * dt, d, rho_p, solid_cp, phi0,
                           phi_max, modulus, drag, heat, ergun_a, ergun_b, gamma, r_gas, k_gas,
                           nusselt, visc)
        if skipping:
            extent = max(disturbed_extent(q0, q1, q2, m, far0, far1, far2), n_solid)
        t = t_stop if last else t + dt
        steps += 1
    return STATUS_OK, steps, t, -1, chokes, contacts
