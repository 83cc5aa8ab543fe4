"""Approximate Riemann fluxes for the 1D Euler equations of an ideal gas.

Every function takes primitive states ``(rho, u, p)`` on the two sides of a face
and returns the physical flux per unit open area ``(mass, momentum, energy)``.
The porosity weighting is applied by the caller.
"""

import math

from ._jit import inline_kernel, kernel

HLLC = 0
HLL = 1
RUSANOV = 2
FLUX_CODES = {"hllc": HLLC, "hll": HLL, "rusanov": RUSANOV}


@inline_kernel
def euler_flux(rho, u, p, gamma):
    """Physical Euler flux of a primitive state."""
    m = rho * u
    energy = p / (gamma - 1.0) + 0.5 * m * u
    return m, m * u + p, u * (energy + p)


@inline_kernel
def _davis_speeds(rl, ul, pl, rr, ur, pr, gamma):
    al = math.sqrt(gamma * pl / rl)
    ar = math.sqrt(gamma * pr / rr)
    return min(ul - al, ur - ar), max(ul + al, ur + ar)


@inline_kernel
def _pick(left, rl, ul, pl, rr, ur, pr):
    """The left state if ``left``, else the right one (selects, not branches)."""
    return (rl if left else rr, ul if left else ur, pl if left else pr)


@inline_kernel
def _upwind_if_supersonic(sl, sr, flux, rl, ul, pl, rr, ur, pr, gamma):
    """``flux``, or the physical flux of the upwind side when both waves leave one side.

    Written with selects, not branches: every face computes both and keeps
    one, which lets LLVM vectorise the face loop.
    """
    left = sl >= 0.0
    rho, u, p = _pick(left, rl, ul, pl, rr, ur, pr)
    g0, g1, g2 = euler_flux(rho, u, p, gamma)
    supersonic = left | (sr <= 0.0)
    return (g0 if supersonic else flux[0], g1 if supersonic else flux[1],
            g2 if supersonic else flux[2])


@inline_kernel
def rusanov(rl, ul, pl, rr, ur, pr, gamma):
    """Local Lax-Friedrichs flux with the largest of the two signal speeds."""
    al = math.sqrt(gamma * pl / rl)
    ar = math.sqrt(gamma * pr / rr)
    s = max(abs(ul) + al, abs(ur) + ar)
    fl0, fl1, fl2 = euler_flux(rl, ul, pl, gamma)
    fr0, fr1, fr2 = euler_flux(rr, ur, pr, gamma)
    el = pl / (gamma - 1.0) + 0.5 * rl * ul * ul
    er = pr / (gamma - 1.0) + 0.5 * rr * ur * ur
    return (0.5 * (fl0 + fr0) - 0.5 * s * (rr - rl),
            0.5 * (fl1 + fr1) - 0.5 * s * (rr * ur - rl * ul),
            0.5 * (fl2 + fr2) - 0.5 * s * (er - el))


@inline_kernel
def hll(rl, ul, pl, rr, ur, pr, gamma):
    """Harten-Lax-van Leer flux with Davis wave-speed estimates."""
    sl, sr = _davis_speeds(rl, ul, pl, rr, ur, pr, gamma)
    fl0, fl1, fl2 = euler_flux(rl, ul, pl, gamma)
    fr0, fr1, fr2 = euler_flux(rr, ur, pr, gamma)
    el = pl / (gamma - 1.0) + 0.5 * rl * ul * ul
    er = pr / (gamma - 1.0) + 0.5 * rr * ur * ur
    inv = 1.0 / (sr - sl)
    mixed = ((sr * fl0 - sl * fr0 + sl * sr * (rr - rl)) * inv,
             (sr * fl1 - sl * fr1 + sl * sr * (rr * ur - rl * ul)) * inv,
             (sr * fl2 - sl * fr2 + sl * sr * (er - el)) * inv)
    return _upwind_if_supersonic(sl, sr, mixed, rl, ul, pl, rr, ur, pr, gamma)


@inline_kernel
def hllc(rl, ul, pl, rr, ur, pr, gamma):
    """HLLC flux (Toro, Spruce & Speares 1994) with Davis wave-speed estimates.

    Restores the contact wave that HLL smears; exact for isolated contacts and
    for gas at rest.  The star-region flux is the physical flux of the star
    state, F(U*) = (rho* S*, rho* S*^2 + p*, S* (E* + p*)), which equals
    F_K + S_K (U*_K - U_K) by construction and needs fewer operations (two
    divisions per face: the contact speed and the star state).
    """
    sl, sr = _davis_speeds(rl, ul, pl, rr, ur, pr, gamma)
    ml = rl * (sl - ul)
    mr = rr * (sr - ur)
    sm = (pr - pl + ul * ml - ur * mr) / (ml - mr)
    left = sm >= 0.0
    rho, u, p = _pick(left, rl, ul, pl, rr, ur, pr)
    s = sl if left else sr
    m = ml if left else mr
    p_star = p + m * (sm - u)
    # rho* = m / (s - sm) and E* = ((s - u) E + (sm - u) (m sm + p)) / (s - sm):
    # one division for the whole star state
    inv = 1.0 / (s - sm)
    e = p / (gamma - 1.0) + 0.5 * rho * u * u
    e_star = inv * ((s - u) * e + (sm - u) * (m * sm + p))
    mass = m * inv * sm
    star = (mass, mass * sm + p_star, sm * (e_star + p_star))
    return _upwind_if_supersonic(sl, sr, star, rl, ul, pl, rr, ur, pr, gamma)


@kernel
def riemann_flux(code, rl, ul, pl, rr, ur, pr, gamma):
    """Dispatch to the flux selected by ``code`` (HLLC, HLL or RUSANOV)."""
    if code == HLLC:
        return hllc(rl, ul, pl, rr, ur, pr, gamma)
    if code == HLL:
        return hll(rl, ul, pl, rr, ur, pr, gamma)
    return rusanov(rl, ul, pl, rr, ur, pr, gamma)
