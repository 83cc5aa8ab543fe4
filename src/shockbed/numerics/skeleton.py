"""The compiled loop of the deformable-skeleton level: gas in a moving porous skeleton.

This is the paper's general model of section 3.1 without its assumptions 9-10:
the grains move, the skeleton carries an intergranular stress sigma(phi), and
gravity g (positive toward the end-wall, x = 0) acts on the grains.

Equations (x from the end-wall; phi = 1 - eps the solid volume fraction;
grains incompressible of density rho_p; K the drag coefficient, w = u - v)::

    (eps rho)_t   + (eps rho u)_x                 = 0
    (eps rho u)_t + (eps (rho u^2 + p))_x         =  p eps_x - K w
    phi_t         + (phi v)_x                     = 0
    (rho_p phi v)_t + (rho_p phi v^2 + phi p + sigma)_x = -p eps_x + K w - rho_p phi g
    E_t + (eps u (rho E_g + p) + v (E_s + phi p + sigma))_x = Q - H_c - rho_p phi v g
    (rho_p c_p phi T_p)_t + (rho_p c_p phi v T_p)_x = -Q + H_c

with E = eps rho E_g + E_s the mixture energy (gas total energy plus the
grains' kinetic and elastic energy E_s = rho_p phi (v^2/2 + e_s(phi)),
de_s/dphi = sigma / (rho_p phi^2)), Q the heat the gas receives from the
grains and H_c the compaction heat (the scheme's dissipation of the grains'
mechanical energy).  E excludes the solid thermal energy; E + the solid
thermal energy + the grains' potential energy rho_p phi g x is conserved.
The gas-pressure force on the grains is -phi p_x = -(phi p)_x + p phi_x; its
non-conservative part and the gas's p eps_x are equal and opposite.  The
drag dissipation K w^2 heats the gas (Baer & Nunziato 1986); with v = 0
this is the rigid level's "consistent" energy.  The gas neglects gravity.

Discretisation (finite volumes on a fixed grid; the grains may occupy any
cells, a cell with phi = 0 is gas; the grains' part is :mod:`.grains`):

- gas: the rigid level's MUSCL-Hancock/HLLC machinery.  A face between two
  occupied cells (or an occupied cell and a wall) is porous: the flux is
  weighted by eps_f = 1 - phi_f from the grains' face values, and the
  momentum update of cell i is -c [eps_+ (F_+ - p_i) - eps_- (F_- - p_i)],
  exactly zero for gas at rest at uniform pressure whatever the porosity.
  The Hancock predictor carries the moving-porosity terms.
- a face between an occupied and an empty cell (both faces of a bed) is a
  porosity jump: the rigid level's well-balanced jump solver between the
  occupied cell's porosity and 1 (exact at rest), the two cells first
  order; the grains of the occupied cell receive the jump's reaction, so
  that mixture momentum is a flux difference.  The faces' class is fixed
  at the gas step's start; the grains' free surface (:mod:`.grains`) is
  the same face seen by the grains.
- grains: see :mod:`.grains` (free surfaces, walls that push and do not
  pull, the support grid, the hydrostatic reconstruction under gravity).
  They may be sub-cycled inside one gas step (their own CFL, the gas
  pressure frozen); the gas then sees the time-averaged face porosity,
  which keeps the conservation exact.
- drag and heat exchange: Strang-split exact relaxations with frozen
  coefficients (``sources``), on the relative velocity, in occupied cells.

Dissipation (issue 18; all off by default): side-wall friction mu_w K sigma P/A
on the grains, static Coulomb friction at rest (``fric``; an implicit
projection in :func:`.grains.grain_update`, held beds exactly at rest), and
the compaction viscosity tau = (mu_c phi / eps) v_x (``mu_c``; one implicit
tridiagonal step per gas step, :func:`.compaction_viscosity.viscous_step`).  Their work
heats the grains: the right-hand side of the E equation above gains
-H_w - H_v and the solid thermal energy's +H_w + H_v, and the momentum of
the grains the friction force and tau_x.

Stress law (:func:`.grains.stress`): zero at or looser than the reference
packing phi0, sigma = rho_p c_s^2 (phi - phi0) (phi_max - phi0) / (phi_max -
phi) when compressed, so sigma'(phi0) = rho_p c_s^2 and sigma diverges at
phi_max; c_s is the dry-skeleton wave speed (``wave_speed``).

The steps this loop shares with the rigid one (gas primitives, ghost cells,
face states, fluxes, the far-state test, probe and field records) are the
narrow kernels of :mod:`~shockbed.numerics.finite_volume`.
"""

import math

import numpy as np

from ._jit import inline_kernel, kernel
from .grain_flux import continuous_fluxes
from .grains import (PHI_VOID, STATUS_PACKING, accumulate, cell_energy, cell_max_packing,
                     elastic_energy,
                     grain_face_states, grain_fluxes, grain_ghosts, grain_primitives,
                     grain_slopes, grain_update, hydrostatic_weight, law_compression_speed,
                     law_energy, law_inverse, law_signal_speed, law_slope, law_speed, law_stress,
                     merge_void,
                     occupied_range, plastic_heat, signal_speed, skeleton_speed, stress,
                     stress_inverse, stress_slope)
from .compaction_viscosity import viscous_step
from .porosity_jump import well_balanced_fluxes
from .reconstruction import limited_slope
from .sources import (BLEND_START, DRAG_NONE, HEAT_ISOTHERMAL, HEAT_NONE, SOURCES_EXACT,
                      blended_conductance_of_logs, blended_drag_rates, drag_factors, drag_step,
                      equilibrium_temperature, exchange_temperatures, log_viscosity_law,
                      size_log)
from .finite_volume import (BC_TRANSMISSIVE, BC_WALL, NG, STATUS_JUMP_UNSUPPORTED,
                            STATUS_MAX_STEPS, STATUS_NONPHYSICAL, STATUS_OK, disturbed_extent,
                            face_fluxes, face_states, field_values, fill_ghosts, interpolate,
                            primitives, probe_values, sample_due, sample_fraction, sample_probes)

__all__ = ["PHI_VOID", "STATUS_PACKING", "advance", "cell_max_packing", "elastic_energy",
           "law_compression_speed", "law_energy", "law_inverse", "law_signal_speed", "law_slope", "law_speed",
           "law_stress", "plastic_heat", "signal_speed", "skeleton_speed", "stress",
           "stress_inverse", "stress_slope"]

#: face classes of the gas (:func:`_classify`)
#: the bed "left Ergun's range" while more than this share of its grain volume was looser
#: than ``sources.BLEND_START`` (a moving face's smeared cells hold less)
DILUTE_SHARE = 0.01

FACE_PLAIN = 0
FACE_POROUS = 1
FACE_JUMP = 2


# -- primitives -----------------------------------------------------------------------------

@kernel
def _layer_primitives(q0, q1, q2, s0, s1, s2, s3, r, u, p, ph, vs, sg, tps, pm, lo, hi, gamma,
                      rho_p, solid_cp, phi0, phi_max, modulus, wave_speed, ratio, memo):
    """Gas and grain primitives of cells lo..hi-1 (an empty cell as :func:`primitives`).

    ``memo``: the cells' elastic energies (:func:`.grains.cell_energy`).

    Returns (status, bad cell, gas signal speed, grain signal speed).
    """
    s_gas = 0.0
    s_solid = 0.0
    for i in range(lo, hi):
        phi = s0[i]
        k = i + NG
        if phi == 0.0:
            inv_q0 = 1.0 / q0[i]
            rho = q0[i] * 1.0
            vel = q1[i] * inv_q0
            pres = (gamma - 1.0) * (q2[i] - 0.5 * q1[i] * vel) * 1.0
            if not (rho > 0.0 and pres > 0.0 and math.isfinite(vel)):
                return STATUS_NONPHYSICAL, i, s_gas, s_solid
            r[k], u[k], p[k] = rho, vel, pres
            ph[k], vs[k], sg[k], tps[k], pm[k] = 0.0, 0.0, 0.0, 0.0, 0.0
            s_gas = max(s_gas, abs(vel) + math.sqrt(gamma * pres * 1.0 * inv_q0))
            continue
        if not (phi > 0.0 and phi < phi_max):
            return STATUS_PACKING, i, s_gas, s_solid
        eps = 1.0 - phi
        m_s = rho_p * phi
        v = s1[i] / m_s
        vel = q1[i] / q0[i]
        top = cell_max_packing(phi, s3[i], ratio)
        eint = q2[i] - 0.5 * s1[i] * v \
            - cell_energy(memo, k, phi, top, phi0, phi_max, modulus, ratio) - 0.5 * q1[i] * vel
        inv = 1.0 / eps      # explicit, so that the driver can reproduce p to the bit
        rho = q0[i] * inv
        pres = (gamma - 1.0) * eint * inv
        if not (rho > 0.0 and pres > 0.0 and math.isfinite(vel) and math.isfinite(v)):
            return STATUS_NONPHYSICAL, i, s_gas, s_solid
        r[k], u[k], p[k] = rho, vel, pres
        ph[k] = phi
        vs[k] = v
        sg[k] = law_stress(phi, top, phi0, phi_max, modulus, ratio)
        tps[k] = s2[i] / (m_s * solid_cp)
        pm[k] = top
        s_gas = max(s_gas, abs(vel) + math.sqrt(gamma * pres / rho))
        s_solid = max(s_solid, abs(v) + law_signal_speed(phi, top, phi0, phi_max, wave_speed,
                                                         ratio))
    return STATUS_OK, -1, s_gas, s_solid


@kernel
def _window(s0, lo, hi, n):
    """The grain window around the occupied cells found in lo..hi-1: one empty cell each side."""
    first, last = occupied_range(s0, max(0, lo), min(n, hi))
    if last == 0:
        return 0, 0
    return max(0, first - 1), min(n, last + 1)


# -- the gas at the grains' faces -------------------------------------------------------------

@kernel
def _classify(ph, gcls, r, u, p, rlf, ulf, plf, rrf, urf, prf, lo, hi, n):
    """Face classes of faces lo..hi; the two cells of a porosity jump get first-order states.

    Returns 1 if the end-wall cell and 2 if the far cell carry grains (bit flags).
    """
    ends = 0
    for f in range(lo, hi + 1):
        occ_l = f > 0 and ph[f - 1 + NG] > 0.0
        occ_r = f < n and ph[f + NG] > 0.0
        cls = FACE_PLAIN
        if f == 0:
            cls = FACE_POROUS if occ_r else FACE_PLAIN
            ends |= 1 if occ_r else 0
        elif f == n:
            cls = FACE_POROUS if occ_l else FACE_PLAIN
            ends |= 2 if occ_l else 0
        elif occ_l and occ_r:
            cls = FACE_POROUS
        elif occ_l or occ_r:
            cls = FACE_JUMP
            for k in (f - 1 + NG, f + NG):
                rlf[k], ulf[k], plf[k] = r[k], u[k], p[k]
                rrf[k], urf[k], prf[k] = r[k], u[k], p[k]
        gcls[f] = cls
    return ends


@kernel
def _gas_nozzle_terms(r, u, p, ph, vs, dph, dvs, rlf, plf, rrf, prf, gcls, lo, hi, half,
                      gamma):
    """Add the moving-porosity terms to the gas's Hancock predictor in the occupied cells.

    With eps(x, t): rho_t = ... - (rho / eps) D_u eps, p_t = ... - (gamma p /
    eps) D_u eps, D_u eps = phi v_x + (v - u) phi_x.  Zero at rest.  A face
    state that would lose positivity falls back to the cell value.  The
    cells of a porosity jump stay first order.
    """
    for i in range(lo, hi):
        k = i + NG
        if ph[k] == 0.0 or gcls[i] == FACE_JUMP or gcls[i + 1] == FACE_JUMP:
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
def _wallface_states(rlf, ulf, plf, rrf, urf, prf, n, ends, gcls, bc_right):
    """Ghost face states at the end-wall and a closed far end: the mirror of the end cell's.

    The moving-porosity terms and the first-order cells of a porosity jump
    change the face states of the end cell, so the ghost's must be its mirror
    again, or gas would cross the wall.  A transmissive far end copies the
    cell's when grains touch it.
    """
    rrf[NG - 1], urf[NG - 1], prf[NG - 1] = rlf[NG], -ulf[NG], plf[NG]
    k = NG + n - 1
    if bc_right == BC_WALL:
        rlf[k + 1], ulf[k + 1], plf[k + 1] = rrf[k], -urf[k], prf[k]
    elif ends & 2 or gcls[n - 1] == FACE_JUMP:
        rlf[k + 1], ulf[k + 1], plf[k + 1] = rrf[k], urf[k], prf[k]


@kernel
def _coupling(r, u, p, ph, rlf, ulf, plf, rrf, urf, prf, gcls, dpg, pc, pf, jl, jr, gfl, gfr,
              lo, hi, order, limiter, gamma):
    """Gas pressures the grains see and the porosity jumps' fluxes at faces lo..hi.

    ``jl``/``jr`` (3, n+1): the jump's mass, momentum and energy fluxes seen
    by the left and the right cell, the momentum already in the occupied
    cell's form F - eps p_i (0 at rest); ``gfl``/``gfr`` the force of the
    jump on the left/right cell's grains.  Returns (status, face, chokes).
    """
    chokes = 0
    for i in range(lo, hi):
        k = i + NG
        pc[i] = p[k]
        flat = order == 1 or gcls[i] == FACE_JUMP or gcls[i + 1] == FACE_JUMP
        dpg[i] = 0.0 if flat else limited_slope(limiter, p[k] - p[k - 1], p[k + 1] - p[k])
    for f in range(lo, hi + 1):
        kl = f + NG - 1
        if gcls[f] != FACE_JUMP:
            pf[f] = 0.5 * (prf[kl] + plf[kl + 1])
            continue
        occ_l = ph[kl] > 0.0
        eps_l = 1.0 - ph[kl]
        eps_r = 1.0 - ph[kl + 1]
        status, a0, a1, a2, j0, j1, j2 = well_balanced_fluxes(
            rrf[kl], urf[kl], prf[kl], eps_l, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], eps_r,
            gamma)
        if status == 2:
            return 2, f, chokes
        chokes += status
        # the occupied cell's momentum flux minus eps p_i; exactly 0 at rest (as the jump
        # solver's own rest branch: a fused a1 - eps p_i would leave a1's rounding error)
        at_rest = urf[kl] == 0.0 and ulf[kl + 1] == 0.0 and prf[kl] == plf[kl + 1]
        jl[0, f], jl[2, f], jr[0, f], jr[2, f] = a0, a2, j0, j2
        jl[1, f], jr[1, f] = a1, j1
        gfl[f], gfr[f] = 0.0, 0.0
        if occ_l:
            pt = p[kl]
            pf[f] = pt
            m = 0.0 if at_rest else a1 - eps_l * pt
            jl[1, f] = m
            # force of the gas on the grains: phi p_i minus the jump's reaction
            gfl[f] = m - (j1 - pt)
        else:
            pt = p[kl + 1]
            pf[f] = pt
            m = 0.0 if at_rest else j1 - eps_r * pt
            jr[1, f] = m
            gfr[f] = (a1 - pt) - m
    return 0, -1, chokes


@kernel
def _gas_update(q0, q1, q2, f0, f1, f2, p, gcls, phf_sum, ef_sum, jl, jr, lo, hi, m, n, c):
    """Advance the gas (and the mixture energy) of cells 0..m-1; faces lo..hi are the grains'.

    Outside lo..hi the plain update; inside, the porous faces weighted by
    the time-averaged face porosity and the jumps' own fluxes.  Clears the
    grain sums and the classes of lo..hi for the next step.
    """
    for f in range(lo, hi + 1):
        if gcls[f] == FACE_POROUS:
            e = 1.0 - phf_sum[f]
            g1 = f1[f]
            f0[f] *= e
            f1[f] *= e
            f2[f] *= e
            # left and right momentum terms e (F - p_i): exactly 0 at rest whatever e
            jl[1, f] = e * (g1 - p[f + NG - 1])
            jr[1, f] = e * (g1 - p[f + NG])
            jl[0, f], jr[0, f], jl[2, f], jr[2, f] = f0[f], f0[f], f2[f], f2[f]
        elif gcls[f] == FACE_PLAIN:
            jl[0, f], jl[1, f], jl[2, f] = f0[f], f1[f], f2[f]
            jr[0, f], jr[1, f], jr[2, f] = f0[f], f1[f], f2[f]
    for i in range(min(lo, m)):
        q0[i] -= c * (f0[i + 1] - f0[i])
        q1[i] -= c * (f1[i + 1] - f1[i])
        q2[i] -= c * (f2[i + 1] - f2[i])
    for i in range(lo, min(hi, m)):
        q0[i] -= c * (jl[0, i + 1] - jr[0, i])
        q1[i] -= c * (jl[1, i + 1] - jr[1, i])
        q2[i] -= c * (jl[2, i + 1] + ef_sum[i + 1] - jr[2, i] - ef_sum[i])
    for i in range(max(hi, 0), m):
        q0[i] -= c * (f0[i + 1] - f0[i])
        q1[i] -= c * (f1[i + 1] - f1[i])
        q2[i] -= c * (f2[i + 1] - f2[i])
    for f in range(lo, hi + 1):
        phf_sum[f] = 0.0
        ef_sum[f] = 0.0
        gcls[f] = FACE_PLAIN


# -- sources ----------------------------------------------------------------------------------

@inline_kernel
def _size_log(memo, k, phi, eps, d):
    """ln(d / (6 (1 - eps))) of the heat exchange (:func:`.sources.conductance_of_logs`) at cell
    ``k``'s packing phi, remembered in ``memo`` rows 3-4 (a bed's phi is unchanged from one
    source half-step to the next)."""
    if memo[3, k] != phi:
        memo[3, k] = phi
        memo[4, k] = size_log(eps, d)
    return memo[4, k]


@kernel
def _apply_sources(q0, q1, q2, s0, s1, s2, s3, lo, hi, h, d, rho_p, solid_cp, phi0, phi_max,
                   modulus, ratio, drag, heat, ergun_a, ergun_b, gamma, r_gas, k_gas, nusselt,
                   visc, memo):
    """Drag(h/2) heat(h) drag(h/2) in the grain-carrying cells of lo..hi-1, on w = u - v.

    The closures are the dense-to-dilute blends of ``sources`` (Ergun and the
    paper's heat exchange, exactly, up to eps = ``sources.BLEND_START``).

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
    log_cp_k = math.log(cp / k_gas)
    half = 0.5 * h
    for i in range(lo, hi):
        phi = s0[i]
        if phi < PHI_VOID:
            # no grains, or dust: the exchange would be a round-off of the gas's momentum
            # and energy, too large for so few grains (velocities of 1e12 m/s were seen)
            continue
        eps = 1.0 - phi
        m_g = q0[i]
        m_s = rho_p * phi
        rho = m_g / eps
        el = cell_energy(memo, i + NG, phi, cell_max_packing(phi, s3[i], ratio), phi0, phi_max,
                         modulus, ratio)
        u = q1[i] / m_g
        v = s1[i] / m_s
        temp = (q2[i] - 0.5 * s1[i] * v - el - 0.5 * q1[i] * u) / (m_g * cv)
        log_mu = log_viscosity_law(temp, visc[0], visc[1], visc[2], visc[3], visc[4])
        decay, reach, beta = 1.0, 0.0, 0.0
        if drag != DRAG_NONE:
            alpha, beta = blended_drag_rates(rho, math.exp(log_mu), eps, d, u - v, drag,
                                             ergun_a, ergun_b)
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
                k = blended_conductance_of_logs(rho, u - v, log_mu, eps, d, cp, k_gas, nusselt,
                                                _size_log(memo, i + NG, phi, eps, d), log_cp_k)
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
def _wall_values(out, p, sg, ph, pm, lo, hi, n, dx, push):
    """End-wall values and the bed's faces.

    T5 = p + sigma of the end-wall cell (+ ``push``, the compaction viscosity's
    stress on the wall in the last step), sigma, its porosity; the near and
    the far face: where phi crosses half the bed's densest packing of the
    moment (the half-maximum edge: a dense bed's faces where phi crosses
    about phi0 / 2, and still the edges of a bed expanded far below that)
    first from the end-wall and first from the far end, linearly
    interpolated between cell centres (a face on a wall is at the wall; NaN
    without grains); the end-wall cell's largest packing (0: elastic law).
    """
    out[0] = p[NG] + sg[NG] + push
    out[1] = sg[NG]
    out[2] = 1.0 - ph[NG]
    out[5] = pm[NG]
    densest = 0.0
    for i in range(lo, hi):
        densest = max(densest, ph[i + NG])
    half_packing = 0.5 * densest
    near = math.nan
    far = math.nan
    for i in range(lo, hi):
        if densest > 0.0 and ph[i + NG] >= half_packing:
            if i == 0:
                near = 0.0
            else:
                a = ph[i + NG - 1]
                near = (i - 0.5 + (half_packing - a) / (ph[i + NG] - a)) * dx
            break
    for i in range(hi - 1, lo - 1, -1):
        if densest > 0.0 and ph[i + NG] >= half_packing:
            if i == n - 1:
                far = n * dx
            else:
                b = ph[i + NG + 1]
                far = (i + 0.5 + (ph[i + NG] - half_packing) / (ph[i + NG] - b)) * dx
            break
    out[3] = near
    out[4] = far


@kernel
def _porosity_values(out, ph, stride):
    """Porosity at the field's cells (:func:`~.finite_volume.field_values`); 1 without grains."""
    for j in range(out.shape[0]):
        cell = j * stride + stride // 2
        out[j] = 1.0 - ph[NG + cell]


@kernel
def _dilute_share(ph, lo, hi, eps_start):
    """Share of the grain volume in cells looser than ``eps_start`` (past Ergun's range)."""
    total = 0.0
    dilute = 0.0
    for i in range(lo, hi):
        phi = ph[i + NG]
        total += phi
        if 1.0 - phi > eps_start:
            dilute += phi
    return dilute / total if total > 0.0 else 0.0


# -- the loop ---------------------------------------------------------------------------------

@kernel
def _grain_steps(q2, s0, s1, s2, s3, ph, vs, sg, tps, pm, work, faces, pf, pc, dpg, gcls, gfl,
                 gfr, phf_sum, ef_sum, sums, lo, hi, n, n_sub, c, dx, order, limiter, rho_p,
                 solid_cp, phi0, phi_max, modulus, wave_speed, gravity, support, bc_right, fric,
                 ratio, diag, memo, scheme):
    """The grains' n_sub steps inside one gas step, the gas pressure frozen.

    ``work`` (5, n + 2 NG): slopes of phi, v, the deviation D and its slope, the
    cells the wall friction held in the last grain step;
    ``faces`` (16, n + 1): face states, fluxes and the weight (0-10; 11-15 the
    viscous solve's scratch, :func:`advance`).  Returns
    (status, bad cell, lowest and highest window bound met, merges).
    """
    dph, dvs, dev, ddev = work[0], work[1], work[2], work[3]
    pl, vl, pr, vr = faces[0], faces[1], faces[2], faces[3]
    gl0, gl1, gr1, gl2, gl3, phf, wf = faces[4], faces[5], faces[6], faces[7], faces[8], \
        faces[9], faces[10]
    weight = 1.0 / n_sub
    c_sub = c * weight
    wdx = rho_p * gravity * dx
    ulo, uhi = lo, hi
    merges = 0
    for sub in range(n_sub):
        if sub > 0:
            lo, hi = _window(s0, lo - 1, hi + 1, n)
            status, bad, _ = grain_primitives(s0, s1, s2, s3, ph, vs, sg, tps, pm, max(0, lo - 1),
                                              min(n, hi + 1), rho_p, solid_cp, phi0, phi_max,
                                              modulus, wave_speed, ratio)
            if status != STATUS_OK:
                return status, bad, ulo, uhi, merges
            ulo, uhi = min(ulo, lo), max(uhi, hi)
        grain_ghosts(ph, vs, sg, tps, pm, n, bc_right)
        hydrostatic_weight(s0, wf, lo, hi, wdx)
        grain_slopes(ph, vs, sg, wf, dph, dvs, dev, ddev, lo, hi, n, order, limiter, gravity,
                     support)
        grain_face_states(ph, vs, sg, pm, wf, dph, dvs, dev, ddev, dpg, pl, vl, pr, vr, lo, hi,
                          0.5 * c_sub, rho_p, phi0, phi_max, modulus, gravity, dx, ratio)
        grain_fluxes(ph, work[4], sg, tps, pm, pl, vl, pr, vr, wf, gl0, gl1, gr1, gl2, gl3, phf,
                     lo, hi, n, c_sub, rho_p, solid_cp, phi0, phi_max, modulus, wave_speed,
                     bc_right, support, fric, gravity, ratio)
        if scheme == 1:
            continuous_fluxes(ph, work[4], tps, pm, pl, vl, pr, vr, wf, gl0, gl1, gr1, gl2, gl3,
                              lo, hi, n, c_sub, rho_p, solid_cp, phi0, phi_max, modulus,
                              wave_speed, bc_right, support, fric, ratio)
        grain_update(q2, s0, s1, s2, s3, ph, vs, sg, pm, work[4], gl0, gl1, gr1, gl2, gl3, phf,
                     pf, pc, gcls, gfl, gfr, lo, hi, c_sub, dx, rho_p, phi0, phi_max, modulus,
                     gravity, fric, ratio, diag, memo)
        accumulate(gl0, gl1, gr1, gl2, phf, pf, wf, gcls, phf_sum, ef_sum, lo, hi, n, support,
                   weight, sums)
        merges += merge_void(q2, s0, s1, s2, s3, ph, vs, sg, tps, pm, lo, hi, n, rho_p, phi0,
                             phi_max, modulus, support, ratio)
    return STATUS_OK, -1, ulo, uhi, merges


@kernel
def advance(q0, q1, q2, s0, s1, s2, s3, dx, t_stop, cfl, gamma, r_gas, k_gas, visc,
            flux, order, limiter, d, rho_p, solid_cp, phi0, phi_max, wave_speed, unloading,
            drag, heat, ergun_a, ergun_b, nusselt, bc_right, max_sub, g_grains, support, fric,
            mu_c, probe_cell, probe_weight, sample_t0, sample_dt, samples, wall_samples,
            field_stride, field_t0, field_dt, field_p, field_eps, max_steps, skip_uniform,
            impulse, dissipation, grain_flux):
    """Advance gas and grains from t = 0 to ``t_stop`` in place.

    Parameters
    ----------
    q0, q1, q2 : ndarray
        Gas mass eps rho and momentum eps rho u per mixture volume, and the
        mixture energy (gas total + grain kinetic + elastic; the gas total
        where there are no grains).
    s0, s1, s2 : ndarray
        Grains on the same grid: volume fraction phi (0: no grains),
        momentum rho_p phi v, thermal energy rho_p c_p phi T_p.
    s3 : ndarray
        phi phi_m, phi_m the largest packing the grains reached (the plastic law's;
        unused with the elastic law).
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
        Reference packing, limit packing and dry-skeleton wave speed c_s (m/s) of the law.
    unloading : float
        The skeleton law: 0 elastic, else plastic with the unloading modulus
        M_u = ``unloading`` x sigma_L'(phi_m) (:func:`.grains.law_stress`).
    drag, heat, ergun_a, ergun_b, nusselt :
        Source options as in ``sources``.
    bc_right : int
        BC_WALL or BC_TRANSMISSIVE at the far end (the grains' too).
    max_sub : int
        Largest number of grain sub-cycles per gas step.
    g_grains : float
        Acceleration of gravity on the grains, m/s^2, positive toward the end-wall.
    support : int
        Face of the support grid (holds grains, passes gas); -1: none.
    fric : float
        Side-wall friction rate mu_w K P/A in 1/m (0: none; :func:`.grains.grain_update`).
    mu_c : float
        Compaction viscosity in Pa s (0: none; :func:`.compaction_viscosity.viscous_step`).
    probe_cell, probe_weight, sample_t0, sample_dt, samples :
        Gas probes as in ``stepper.advance``; ``wall_samples`` (6, n_samples)
        gets T5 = p + sigma, sigma and the porosity of the end-wall cell, the
        bed's near and far face (m) and the end-wall cell's phi_m (:func:`_wall_values`).
    field_stride, field_t0, field_dt, field_p, field_eps :
        Pressure and porosity fields (zero-size arrays: off).
    max_steps : int
        Safety limit.
    skip_uniform : bool
        Leave the undisturbed far gas out of the update (exact).
    impulse : ndarray
        (8,): accumulates the time integrals of the momentum flux through the
        end-wall and the far end (mixture), the grid's push on the grains and
        (slot 4) gravity's force; slot 3 counts grain steps, slot 5 gets the
        largest share of the grain volume in cells looser than
        ``sources.BLEND_START`` (past Ergun's range), slot 6 the void merges,
        slot 7 the time during which that share exceeded :data:`DILUTE_SHARE`.
    dissipation : ndarray
        (10,): the friction impulse and heat per area and the compaction-heat
        diagnostics (:func:`.grains.grain_update`; slots 2, 4 and 9 start at 0), the
        viscous heat per area (slot 7), the plastic heat per area and its most
        negative value in a cell and step (slots 8, 9).
    grain_flux : int
        The grains' interior and free-surface fluxes (``grain_flux.GRAIN_FLUX_CODES``; 0, the
        default, Lax-Friedrichs).

    Returns
    -------
    tuple
        (status, steps, t, bad cell, jump chokes).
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
    ph = np.zeros(ng)
    vs = np.zeros(ng)
    sg = np.zeros(ng)
    tps = np.zeros(ng)
    pm = np.zeros(ng)
    ratio = unloading
    work = np.zeros((5, ng))
    # the cells' elastic energies (grains.cell_energy) and their heat exchange's size log
    memo = np.full((5, ng), np.nan)
    faces = np.zeros((16, n + 1))
    dpg = np.zeros(n)
    pc = np.zeros(n)
    pf = np.zeros(n + 1)
    gcls = np.zeros(n + 1, dtype=np.int64)
    jl = np.zeros((3, n + 1))
    jr = np.zeros((3, n + 1))
    gfl = np.zeros(n + 1)
    gfr = np.zeros(n + 1)
    phf_sum = np.zeros(n + 1)
    ef_sum = np.zeros(n + 1)
    sums = np.zeros(4)
    modulus = rho_p * wave_speed * wave_speed
    has_sources = drag != DRAG_NONE or heat != HEAT_NONE
    n_probes = probe_cell.shape[0]
    n_samples = samples.shape[2]
    prev = np.zeros((n_probes, 3))
    now = np.zeros((n_probes, 3))
    wprev = np.zeros(6)
    wnow = np.zeros(6)
    n_field_t = field_p.shape[0]
    n_field_x = field_p.shape[1] if n_field_t > 0 else 0
    fprev = np.zeros(n_field_x)
    fnow = np.zeros(n_field_x)
    feprev = np.zeros(n_field_x)
    fenow = np.zeros(n_field_x)

    # far state and the extent of the disturbance (as in the rigid loop)
    lo, hi = _window(s0, 0, n, n)
    bad, _ = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, 0, lo)
    if bad < 0:
        bad, _ = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, hi, n)
    if bad >= 0:
        return STATUS_NONPHYSICAL, 0, 0.0, bad, 0
    status, bad, _, _ = _layer_primitives(q0, q1, q2, s0, s1, s2, s3, r, u, p, ph, vs, sg, tps,
                                          pm, lo, hi, gamma, rho_p, solid_cp, phi0, phi_max,
                                          modulus, wave_speed, ratio, memo)
    if status != STATUS_OK:
        return status, 0, 0.0, bad, 0
    for i in range(n):
        # grains at rest at the start are held by the friction (if any) until a step moves them
        work[4, i + NG] = 1.0 if s0[i] > 0.0 and s1[i] == 0.0 else 0.0
    s_far = abs(u[NG + n - 1]) + math.sqrt(gamma * p[NG + n - 1] / r[NG + n - 1])
    far0, far1, far2 = q0[n - 1], q1[n - 1], q2[n - 1]
    far_flux = far1 * u[NG + n - 1] + p[NG + n - 1]   # momentum flux of the far gas
    skipping = skip_uniform and bc_right == BC_TRANSMISSIVE and hi < n
    extent = disturbed_extent(q0, q1, q2, n, far0, far1, far2) if skipping else n
    extent = max(extent, hi + 1)
    widen = 4

    t = 0.0
    t_prev = 0.0
    tau_wall = 0.0
    steps = 0
    chokes = 0
    next_sample = 0
    next_field = 0
    while True:
        m = min(n, extent + widen)
        top = min(n, m + 2)
        glo, ghi = max(0, lo - 1), min(n, hi + 1)
        bad, s_gas = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, 0, min(glo, top))
        if bad < 0 and ghi < top:
            bad, s_hi = primitives(q0, q1, q2, r, u, p, n, 0, 1.0, gamma, ghi, top)
            s_gas = max(s_gas, s_hi)
        if bad >= 0:
            return STATUS_NONPHYSICAL, steps, t, bad, chokes
        status, bad, s_layer, s_solid = _layer_primitives(
            q0, q1, q2, s0, s1, s2, s3, r, u, p, ph, vs, sg, tps, pm, glo, ghi, gamma, rho_p,
            solid_cp, phi0, phi_max, modulus, wave_speed, ratio, memo)
        if status != STATUS_OK:
            return status, steps, t, bad, chokes
        s_gas = max(s_gas, s_layer)
        if top < n:
            s_gas = max(s_gas, s_far)
        fill_ghosts(r, u, p, n, BC_WALL, bc_right, 1.0, 1.0)
        # samples passed during the last step
        while sample_due(next_sample, n_samples, sample_t0, sample_dt, t):
            frac = sample_fraction(next_sample, sample_t0, sample_dt, t_prev, t)
            sample_probes(samples, next_sample, probe_cell, probe_weight, r, u, p, r_gas, frac,
                          prev, now)
            _wall_values(wnow, p, sg, ph, pm, lo, hi, n, dx, tau_wall)
            interpolate(wall_samples[:, next_sample], wprev, wnow, frac)
            next_sample += 1
        while sample_due(next_field, n_field_t, field_t0, field_dt, t):
            frac = sample_fraction(next_field, field_t0, field_dt, t_prev, t)
            field_values(fnow, p, field_stride)
            _porosity_values(fenow, ph, field_stride)
            interpolate(field_p[next_field], fprev, fnow, frac)
            interpolate(field_eps[next_field], feprev, fenow, frac)
            next_field += 1
        dilute = _dilute_share(ph, lo, hi, BLEND_START)
        impulse[5] = max(impulse[5], dilute)
        if t >= t_stop:
            break
        if steps >= max_steps:
            return STATUS_MAX_STEPS, steps, t, -1, chokes
        probe_values(prev, probe_cell, probe_weight, r, u, p, r_gas)
        _wall_values(wprev, p, sg, ph, pm, lo, hi, n, dx, tau_wall)
        field_values(fprev, p, field_stride)
        _porosity_values(feprev, ph, field_stride)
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
            _apply_sources(q0, q1, q2, s0, s1, s2, s3, lo, hi, 0.5 * dt, d, rho_p, solid_cp,
                           phi0, phi_max, modulus, ratio, drag, heat, ergun_a, ergun_b, gamma,
                           r_gas, k_gas, nusselt, visc, memo)
            status, bad, _, _ = _layer_primitives(
                q0, q1, q2, s0, s1, s2, s3, r, u, p, ph, vs, sg, tps, pm, lo, hi, gamma, rho_p,
                solid_cp, phi0, phi_max, modulus, wave_speed, ratio, memo)
            if status != STATUS_OK:
                return status, steps, t, bad, chokes
            fill_ghosts(r, u, p, n, BC_WALL, bc_right, 1.0, 1.0)

        # gas face states, the porosity jumps first order, the moving-porosity terms
        grain_ghosts(ph, vs, sg, tps, pm, n, bc_right)
        grain_slopes(ph, vs, sg, faces[10], work[0], work[1], work[2], work[3], lo, hi, n,
                     order, limiter, 0.0, support)
        face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, m + 3, order, limiter, 0.5 * c,
                    gamma, -10)
        ends = _classify(ph, gcls, r, u, p, rlf, ulf, plf, rrf, urf, prf, lo, hi, n)
        _gas_nozzle_terms(r, u, p, ph, vs, work[0], work[1], rlf, plf, rrf, prf, gcls, lo, hi,
                          0.5 * c, gamma)
        _wallface_states(rlf, ulf, plf, rrf, urf, prf, n, ends, gcls, bc_right)
        status, bad, jstat = _coupling(r, u, p, ph, rlf, ulf, plf, rrf, urf, prf, gcls, dpg, pc,
                                       pf, jl, jr, gfl, gfr, lo, hi, order, limiter, gamma)
        if status != 0:
            return STATUS_JUMP_UNSUPPORTED, steps, t, bad, chokes
        chokes += jstat

        # grains, sub-cycled with the gas pressure frozen
        for j in range(4):
            sums[j] = 0.0
        status, bad, ulo, uhi, merges = _grain_steps(
            q2, s0, s1, s2, s3, ph, vs, sg, tps, pm, work, faces, pf, pc, dpg, gcls, gfl, gfr,
            phf_sum, ef_sum, sums, lo, hi, n, n_sub, c, dx, order, limiter, rho_p, solid_cp,
            phi0, phi_max, modulus, wave_speed, g_grains, support, bc_right, fric, ratio,
            dissipation, memo, grain_flux)
        if status != STATUS_OK:
            return status, steps, t, bad, chokes
        if mu_c > 0.0:
            # the compaction viscosity once per gas step, implicit (no step limit)
            vlo, vhi = _window(s0, ulo - 1, uhi + 1, n)
            viscous_step(q2, s0, s1, s2, work[4], vlo, vhi, n, c, dx, rho_p, mu_c, support,
                         bc_right, faces[11:16], dissipation, sums, 1.0)
            # the viscous stress's push on the end-wall joins T5 (its impulse is the wall's)
            tau_wall = -faces[12, 0] if vlo == 0 else 0.0
        impulse[3] += n_sub
        impulse[6] += merges
        if dilute > DILUTE_SHARE:
            impulse[7] += dt

        # gas fluxes: plain ones everywhere, weighted by the face porosity in the layer
        face_fluxes(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, m + 1, n, 0, 1.0, flux, 0, gamma)
        uhi = min(uhi, m)
        # mixture momentum through the end-wall and the far end (wall forces), the grid's
        # push and gravity's pull on the grains
        wall0 = f1[0]
        if gcls[0] == FACE_POROUS:
            wall0 = f1[0] * (1.0 - phf_sum[0]) + phf_sum[0] * pf[0]
        wall1 = f1[n] if m == n else far_flux
        if gcls[n] == FACE_POROUS and uhi == n:
            wall1 = f1[n] * (1.0 - phf_sum[n]) + phf_sum[n] * pf[n]
        _gas_update(q0, q1, q2, f0, f1, f2, p, gcls, phf_sum, ef_sum, jl, jr, ulo, uhi, m, n, c)
        impulse[0] += dt * (wall0 + sums[0])
        impulse[1] += dt * (wall1 + sums[1])
        impulse[2] += dt * sums[2]
        impulse[4] += dt * sums[3]

        if has_sources:
            lo, hi = _window(s0, ulo - 1, uhi + 1, n)
            _apply_sources(q0, q1, q2, s0, s1, s2, s3, lo, hi, 0.5 * dt, d, rho_p, solid_cp,
                           phi0, phi_max, modulus, ratio, drag, heat, ergun_a, ergun_b, gamma,
                           r_gas, k_gas, nusselt, visc, memo)
        lo, hi = _window(s0, ulo - 1, uhi + 1, n)
        if skipping:
            extent = max(disturbed_extent(q0, q1, q2, m, far0, far1, far2), uhi + 1)
        t = t_stop if last else t + dt
        steps += 1
    return STATUS_OK, steps, t, -1, chokes
