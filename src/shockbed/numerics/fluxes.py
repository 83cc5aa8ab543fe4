"""Approximate Riemann fluxes for the 1D Euler equations of an ideal gas.

Every function takes primitive states ``(rho, u, p)`` on the two sides of a face
and returns the physical flux per unit open area ``(mass, momentum, energy)``.
The porosity weighting is applied by the caller.
"""

from ._jit import kernel

HLLC = 0
HLL = 1
RUSANOV = 2
FLUX_CODES = {"hllc": HLLC, "hll": HLL, "rusanov": RUSANOV}


@kernel
def euler_flux(rho, u, p, gamma):
    """Physical Euler flux of a primitive state."""
    m = rho * u
    energy = p / (gamma - 1.0) + 0.5 * m * u
    return m, m * u + p, u * (energy + p)


@kernel
def _davis_speeds(rl, ul, pl, rr, ur, pr, gamma):
    al = (gamma * pl / rl) ** 0.5
    ar = (gamma * pr / rr) ** 0.5
    return min(ul - al, ur - ar), max(ul + al, ur + ar)


@kernel
def rusanov(rl, ul, pl, rr, ur, pr, gamma):
    """Local Lax-Friedrichs flux with the largest of the two signal speeds."""
    al = (gamma * pl / rl) ** 0.5
    ar = (gamma * pr / rr) ** 0.5
    s = max(abs(ul) + al, abs(ur) + ar)
    fl0, fl1, fl2 = euler_flux(rl, ul, pl, gamma)
    fr0, fr1, fr2 = euler_flux(rr, ur, pr, gamma)
    el = pl / (gamma - 1.0) + 0.5 * rl * ul * ul
    er = pr / (gamma - 1.0) + 0.5 * rr * ur * ur
    return (0.5 * (fl0 + fr0) - 0.5 * s * (rr - rl),
            0.5 * (fl1 + fr1) - 0.5 * s * (rr * ur - rl * ul),
            0.5 * (fl2 + fr2) - 0.5 * s * (er - el))


@kernel
def hll(rl, ul, pl, rr, ur, pr, gamma):
    """Harten-Lax-van Leer flux with Davis wave-speed estimates."""
    sl, sr = _davis_speeds(rl, ul, pl, rr, ur, pr, gamma)
    if sl >= 0.0:
        return euler_flux(rl, ul, pl, gamma)
    if sr <= 0.0:
        return euler_flux(rr, ur, pr, gamma)
    fl0, fl1, fl2 = euler_flux(rl, ul, pl, gamma)
    fr0, fr1, fr2 = euler_flux(rr, ur, pr, gamma)
    el = pl / (gamma - 1.0) + 0.5 * rl * ul * ul
    er = pr / (gamma - 1.0) + 0.5 * rr * ur * ur
    inv = 1.0 / (sr - sl)
    return ((sr * fl0 - sl * fr0 + sl * sr * (rr - rl)) * inv,
            (sr * fl1 - sl * fr1 + sl * sr * (rr * ur - rl * ul)) * inv,
            (sr * fl2 - sl * fr2 + sl * sr * (er - el)) * inv)


@kernel
def hllc(rl, ul, pl, rr, ur, pr, gamma):
    """HLLC flux (Toro, Spruce & Speares 1994) with Davis wave-speed estimates.

    Restores the contact wave that HLL smears; exact for isolated contacts and
    for gas at rest.  The star-region flux is the physical flux of the star
    state, F(U*) = (rho* S*, rho* S*^2 + p*, S* (E* + p*)), which equals
    F_K + S_K (U*_K - U_K) by construction and needs fewer operations.
    """
    sl, sr = _davis_speeds(rl, ul, pl, rr, ur, pr, gamma)
    if sl >= 0.0:
        return euler_flux(rl, ul, pl, gamma)
    if sr <= 0.0:
        return euler_flux(rr, ur, pr, gamma)
    ml = rl * (sl - ul)
    mr = rr * (sr - ur)
    sm = (pr - pl + ul * ml - ur * mr) / (ml - mr)
    if sm >= 0.0:
        rho, u, p, s, m = rl, ul, pl, sl, ml
    else:
        rho, u, p, s, m = rr, ur, pr, sr, mr
    p_star = p + m * (sm - u)
    r_star = m / (s - sm)
    e = p / (gamma - 1.0) + 0.5 * rho * u * u
    e_star = r_star * (e / rho + (sm - u) * (sm + p / m))
    mass = r_star * sm
    return mass, mass * sm + p_star, sm * (e_star + p_star)


@kernel
def riemann_flux(code, rl, ul, pl, rr, ur, pr, gamma):
    """Dispatch to the flux selected by ``code`` (HLLC, HLL or RUSANOV)."""
    if code == HLLC:
        return hllc(rl, ul, pl, rr, ur, pr, gamma)
    if code == HLL:
        return hll(rl, ul, pl, rr, ur, pr, gamma)
    return rusanov(rl, ul, pl, rr, ur, pr, gamma)
