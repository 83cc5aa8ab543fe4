"""The finite-volume steps both compiled loops share: narrow kernels with named indices.

The rigid loop (:mod:`~shockbed.numerics.stepper`) and the deformable one
(:mod:`~shockbed.numerics.skeleton`) are built from the same steps on the same
ghosted arrays:

- :func:`primitives`: superficial conserved variables to the primitive state;
- :func:`fill_ghosts`: the boundary cells (wall, transmissive, reservoir);
- :func:`face_states`: limited MUSCL face values with the Hancock half-step;
- :func:`face_fluxes`: the Riemann fluxes and the porosity jump's;
- :func:`disturbed_extent`: where the undisturbed far state begins;
- :func:`probe_values`, :func:`sample_probes`, :func:`field_values`,
  :func:`interpolate`, :func:`sample_due`, :func:`sample_fraction`: the
  probe and field records at sample times that fall between two steps.

Arrays of primitives and face values are ghosted: cell i of the domain is
index ``i + NG``.  Faces are numbered from the left boundary: face f lies
between cells f-1 and f.
"""

import math

from ._jit import inline_kernel, kernel
from .fluxes import HLL, HLLC, hll, hllc, rusanov
from .porosity_jump import NAIVE, naive_fluxes, well_balanced_fluxes
from .reconstruction import hancock_predictor, limited_slope

NG = 2  # ghost cells on each side

BC_WALL = 0
BC_TRANSMISSIVE = 1
BC_RESERVOIR = 2

#: boundary name -> code ("reservoir": right only, a fixed density and pressure)
BC_CODES = {"wall": BC_WALL, "transmissive": BC_TRANSMISSIVE, "reservoir": BC_RESERVOIR}

STATUS_OK = 0
STATUS_NONPHYSICAL = 1
STATUS_JUMP_UNSUPPORTED = 2
STATUS_MAX_STEPS = 3

#: relative slack of the sample-time tests (a sample due at t must not slip a step on round-off)
SAMPLE_SLACK = 1e-14


@kernel
def primitives(q0, q1, q2, r, u, p, n, n_layer, eps, gamma, lo, hi):
    """Primitive state of cells lo..hi-1 into the ghosted arrays.

    Returns (bad cell or -1, largest signal speed |u| + a).
    """
    smax = 0.0
    inv_eps = 1.0 / eps
    for i in range(lo, hi):
        porous = i < n_layer
        phi = eps if porous else 1.0
        inv_phi = inv_eps if porous else 1.0
        inv_q0 = 1.0 / q0[i]      # the one division per cell
        rho = q0[i] * inv_phi
        vel = q1[i] * inv_q0
        pres = (gamma - 1.0) * (q2[i] - 0.5 * q1[i] * vel) * inv_phi
        if not (rho > 0.0 and pres > 0.0 and math.isfinite(vel)):
            return i, smax
        k = i + NG
        r[k] = rho
        u[k] = vel
        p[k] = pres
        s = abs(vel) + math.sqrt(gamma * pres * phi * inv_q0)
        if s > smax:
            smax = s
    return -1, smax


@kernel
def fill_ghosts(r, u, p, n, bc_left, bc_right, rho_res, p_res):
    """Ghost cells of the primitive arrays (n cells) from the two boundary codes."""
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
def face_states(r, u, p, rlf, ulf, plf, rrf, urf, prf, k_hi, order, limiter, half, gamma,
                jump_cell):
    """Face values of ghosted cells 1 .. k_hi-1 (limited MUSCL slopes).

    ``half`` = dt/(2 dx) applies the Hancock half-step; 0 gives the plain
    MUSCL face values used by the Runge-Kutta stages.  The two cells touching
    the porosity jump (ghosted ``jump_cell`` and ``jump_cell + 1``; -1: no
    jump) stay first order: a slope across the jump would break rest.
    """
    for k in range(1, k_hi):
        rk, uk, pk = r[k], u[k], p[k]
        # selects, not branches, so that the loop vectorises
        flat = (order == 1) | (k == jump_cell) | (k == jump_cell + 1)
        dr = 0.0 if flat else limited_slope(limiter, rk - r[k - 1], r[k + 1] - rk)
        du = 0.0 if flat else limited_slope(limiter, uk - u[k - 1], u[k + 1] - uk)
        dp = 0.0 if flat else limited_slope(limiter, pk - p[k - 1], p[k + 1] - pk)
        a0, a1, a2, b0, b1, b2 = hancock_predictor(rk, uk, pk, dr, du, dp, half, gamma)
        # positivity fallback: first order in this cell
        bad = (a0 <= 0.0) | (a2 <= 0.0) | (b0 <= 0.0) | (b2 <= 0.0)
        rlf[k] = rk if bad else a0
        ulf[k] = uk if bad else a1
        plf[k] = pk if bad else a2
        rrf[k] = rk if bad else b0
        urf[k] = uk if bad else b1
        prf[k] = pk if bad else b2


@inline_kernel
def _store_flux(f0, f1, f2, f, a0, a1, a2, porous_faces, eps):
    """Superficial flux of face f: the open-area flux times the face's porosity."""
    phi = eps if f < porous_faces else 1.0
    f0[f] = phi * a0
    f1[f] = phi * a1
    f2[f] = phi * a2


@kernel
def face_fluxes(rlf, ulf, plf, rrf, urf, prf, f0, f1, f2, f_hi, n, n_layer, eps, flux,
                interface, gamma):
    """Superficial fluxes of faces 0 .. f_hi-1 (face f between cells f-1 and f).

    Returns (status of the jump solver, jump flux seen from the gas side).
    At the jump face ``f0..f2`` hold the flux seen from the layer side.
    """
    # one loop per flux (the choice outside the loop, so that it vectorises); the
    # jump face gets a plain flux here and its own below
    porous_faces = n_layer if n_layer < n else n + 1   # faces f < porous_faces: phi = eps
    if flux == HLLC:
        for f in range(f_hi):
            kl = f + NG - 1
            a0, a1, a2 = hllc(rrf[kl], urf[kl], prf[kl], rlf[kl + 1], ulf[kl + 1], plf[kl + 1],
                              gamma)
            _store_flux(f0, f1, f2, f, a0, a1, a2, porous_faces, eps)
    elif flux == HLL:
        for f in range(f_hi):
            kl = f + NG - 1
            a0, a1, a2 = hll(rrf[kl], urf[kl], prf[kl], rlf[kl + 1], ulf[kl + 1], plf[kl + 1],
                             gamma)
            _store_flux(f0, f1, f2, f, a0, a1, a2, porous_faces, eps)
    else:
        for f in range(f_hi):
            kl = f + NG - 1
            a0, a1, a2 = rusanov(rrf[kl], urf[kl], prf[kl], rlf[kl + 1], ulf[kl + 1],
                                 plf[kl + 1], gamma)
            _store_flux(f0, f1, f2, f, a0, a1, a2, porous_faces, eps)
    has_jump = 0 < n_layer < n
    if not has_jump or n_layer >= f_hi:
        return 0, 0.0, 0.0, 0.0
    kl = n_layer + NG - 1
    if interface == NAIVE:
        status, a0, a1, a2, j0, j1, j2 = naive_fluxes(
            flux, rrf[kl], urf[kl], prf[kl], eps, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], 1.0, gamma)
    else:
        status, a0, a1, a2, j0, j1, j2 = well_balanced_fluxes(
            rrf[kl], urf[kl], prf[kl], eps, rlf[kl + 1], ulf[kl + 1], plf[kl + 1], 1.0, gamma)
    f0[n_layer] = a0
    f1[n_layer] = a1
    f2[n_layer] = a2
    return status, j0, j1, j2


@kernel
def disturbed_extent(q0, q1, q2, hi, far0, far1, far2):
    """1 + index of the last cell (below ``hi``) that differs from the far state."""
    j = hi
    while j > 0 and q0[j - 1] == far0 and q1[j - 1] == far1 and q2[j - 1] == far2:
        j -= 1
    return j


# -- records at the sample times ----------------------------------------------------------

@inline_kernel
def sample_due(k, count, t0, step, t):
    """Whether point ``k`` of the grid t0 + k step (``count`` points) lies at or before t."""
    return k < count and t0 + k * step <= t * (1.0 + SAMPLE_SLACK)


@inline_kernel
def sample_fraction(k, t0, step, t_prev, t):
    """Where grid point ``k`` lies in the last step [t_prev, t]: 0 .. 1 (1: an empty step)."""
    tk = t0 + k * step
    return 1.0 if t == t_prev else (tk - t_prev) / (t - t_prev)


@kernel
def probe_values(prev, probe_cell, probe_weight, r, u, p, r_gas):
    """Pressure, temperature and velocity of every probe into ``prev`` (n_probes, 3)."""
    for j in range(probe_cell.shape[0]):
        k = probe_cell[j] + NG
        w = probe_weight[j]
        prev[j, 0] = (1.0 - w) * p[k] + w * p[k + 1]
        prev[j, 1] = (1.0 - w) * p[k] / (r[k] * r_gas) + w * p[k + 1] / (r[k + 1] * r_gas)
        prev[j, 2] = (1.0 - w) * u[k] + w * u[k + 1]


@kernel
def sample_probes(out, slot, probe_cell, probe_weight, r, u, p, r_gas, frac, prev, now):
    """Probe values at a sample time into ``out[:, :, slot]``.

    ``frac`` in [0, 1] interpolates linearly between the values at the start
    of the last step (``prev``) and the current state (written to ``now``).
    """
    probe_values(now, probe_cell, probe_weight, r, u, p, r_gas)
    for j in range(probe_cell.shape[0]):
        for v in range(3):
            out[j, v, slot] = prev[j, v] + frac * (now[j, v] - prev[j, v])


@kernel
def field_values(out, p, stride):
    """The field's cells of a ghosted array: the middle cell of every ``stride`` cells."""
    for j in range(out.shape[0]):
        out[j] = p[NG + j * stride + stride // 2]


@kernel
def interpolate(out, prev, now, frac):
    """out = prev + frac (now - prev), element by element: a record between two steps."""
    for j in range(out.shape[0]):
        out[j] = prev[j] + frac * (now[j] - prev[j])
