"""Fluxes at the face where the porosity jumps (the layer surface).

The quasi-1D equations carry the non-conservative product p dphi/dx.  At a
stationary jump of phi it is resolved by a stationary wave across which the
smooth-transition (isentropic nozzle) relations hold: the superficial mass flux
phi*rho*u, the total enthalpy and the entropy are continuous, the momentum
flux is not.  ``well_balanced_fluxes`` solves the Riemann problem that contains
this stationary wave (in the spirit of Andrianov & Warnecke 2004, Kroner &
Thanh 2005): one scalar unknown, the pressure on the upstream side of the
stationary wave, found by a safeguarded root search.  The pressure-function
wave curves are Toro's (ch. 4).  When the contraction chokes, the upstream
side is held at the critical Mach number and the downstream side is sonic
(the resonant solution).

``naive_fluxes`` is the discretisation one writes without thinking about the
jump: a standard Riemann flux on the superficial (phi-weighted) states and the
source p dphi/dx evaluated with cell pressures.  It is kept only to show that
it fails even for gas at rest.

All functions return superficial fluxes (already multiplied by phi) as seen by
the cell on the left of the face and by the cell on the right.
"""

import math

from ._jit import kernel

from .fluxes import euler_flux, riemann_flux

WELL_BALANCED = 0
NAIVE = 1
INTERFACE_CODES = {"wellbalanced": WELL_BALANCED, "naive": NAIVE}

_RES_ZERO_VELOCITY = 0   # left wave curve: u_L - f_L(p)
_RES_MACH = 1            # Mach number behind the left wave minus a target
_RES_MATCH = 2           # mapped state's velocity minus the right wave curve's


@kernel
def _pressure_function(p, rk, pk, gamma):
    """Toro's f_K(p) and the density behind the wave (shock or rarefaction)."""
    ak = math.sqrt(gamma * pk / rk)
    if p > pk:
        gm = (gamma - 1.0) / (gamma + 1.0)
        f = (p - pk) * math.sqrt(2.0 / ((gamma + 1.0) * rk) / (p + gm * pk))
        ratio = p / pk
        rho = rk * (ratio + gm) / (gm * ratio + 1.0)
    else:
        f = 2.0 * ak / (gamma - 1.0) * ((p / pk) ** ((gamma - 1.0) / (2.0 * gamma)) - 1.0)
        rho = rk * (p / pk) ** (1.0 / gamma)
    return f, rho


@kernel
def subsonic_mach(area_ratio, gamma):
    """Subsonic Mach number M with A/A*(M) = ``area_ratio`` (>= 1; 1 if below).

    Newton on ln(A/A*), convex and decreasing on (0, 1), started below the root
    at (2/(gamma+1))^k / ratio, so it converges monotonically.
    """
    if area_ratio <= 1.0:
        return 1.0
    k = (gamma + 1.0) / (2.0 * (gamma - 1.0))
    c = 0.5 * (gamma - 1.0)
    target = math.log(area_ratio)
    m = (2.0 / (gamma + 1.0)) ** k / area_ratio
    for _ in range(60):
        q = 1.0 + c * m * m
        g = -math.log(m) + k * math.log(2.0 * q / (gamma + 1.0)) - target
        dg = -1.0 / m + 2.0 * k * c * m / q
        step = g / dg
        m -= step
        if abs(step) < 1e-15 * m:
            break
    return min(m, 1.0)


@kernel
def _area_mach(m, gamma):
    """A/A* of isentropic flow at Mach number m."""
    k = (gamma + 1.0) / (2.0 * (gamma - 1.0))
    return (2.0 / (gamma + 1.0) * (1.0 + 0.5 * (gamma - 1.0) * m * m)) ** k / m


@kernel
def steady_map(rho, u, p, phi_from, phi_to, gamma):
    """State at porosity ``phi_to`` joined to (rho, u, p) at ``phi_from`` by steady flow.

    Keeps phi*rho*u, total enthalpy and entropy; subsonic branch.  If the
    contraction would choke, the returned state is sonic (the caller decides
    whether the choked solution applies).
    """
    if u == 0.0 or phi_from == phi_to:
        return rho, u, p
    theta = p / rho
    mach = abs(u) / math.sqrt(gamma * theta)
    ratio = phi_to / phi_from * _area_mach(mach, gamma)
    mach_to = subsonic_mach(ratio, gamma)
    c = 0.5 * (gamma - 1.0)
    theta_to = theta * (1.0 + c * mach * mach) / (1.0 + c * mach_to * mach_to)
    p_to = p * (theta_to / theta) ** (gamma / (gamma - 1.0))
    u_to = math.copysign(mach_to * math.sqrt(gamma * theta_to), u)
    return p_to / theta_to, u_to, p_to


@kernel
def _residual(kind, p, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma):
    fl, rho = _pressure_function(p, rl, pl, gamma)
    u = ul - fl
    if kind == _RES_ZERO_VELOCITY:
        return u
    if kind == _RES_MACH:
        return u / math.sqrt(gamma * p / rho) - target
    r2, u2, p2 = steady_map(rho, u, p, phl, phr, gamma)
    fr, _ = _pressure_function(p2, rr, pr, gamma)
    return u2 - (ur + fr)


@kernel
def _root_decreasing(kind, lo, hi, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma):
    """Root of a residual decreasing in p on [lo, hi] (Illinois in log p).

    The bracket is widened geometrically until the signs differ; the search
    stops at a few ulps.
    """
    glo = _residual(kind, lo, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma)
    for _ in range(200):
        if glo > 0.0:
            break
        lo *= 0.1
        glo = _residual(kind, lo, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma)
    ghi = _residual(kind, hi, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma)
    for _ in range(200):
        if ghi < 0.0:
            break
        hi *= 10.0
        ghi = _residual(kind, hi, rl, ul, pl, rr, ur, pr, phl, phr, target, gamma)
    if glo == 0.0:
        return lo
    if ghi == 0.0:
        return hi
    a, b = math.log(lo), math.log(hi)
    ga, gb = glo, ghi
    side = 0
    for _ in range(200):
        c = (a * gb - b * ga) / (gb - ga)
        gc = _residual(kind, math.exp(c), rl, ul, pl, rr, ur, pr, phl, phr, target, gamma)
        if gc == 0.0 or abs(b - a) < 1e-15:
            return math.exp(c)
        if gc > 0.0:
            a, ga = c, gc
            if side == 1:
                gb *= 0.5
            side = 1
        else:
            b, gb = c, gc
            if side == -1:
                ga *= 0.5
            side = -1
        if abs(b - a) < 4e-16 * max(1.0, abs(c)):
            break
    return math.exp(0.5 * (a + b))


@kernel
def _face_states_forward(rl, ul, pl, phl, rr, ur, pr, phr, p_rest, gamma):
    """Face states when the flow at the stationary wave goes left -> right.

    ``p_rest`` is the pressure at which the left wave brings the gas to rest
    (the upper end of the search).  Returns (status, left face state, right
    face state); status 0 = regular, 1 = choked (resonant), 2 = no subsonic
    solution (unsupported).
    """
    # highest Mach number the upstream side may reach without choking
    mach_max = subsonic_mach(phl / phr, gamma) if phr < phl else 1.0
    p_star = _root_decreasing(_RES_MATCH, 0.5 * p_rest, p_rest,
                              rl, ul, pl, rr, ur, pr, phl, phr, 0.0, gamma)
    fl, r_star = _pressure_function(p_star, rl, pl, gamma)
    u_star = ul - fl
    status = 0
    if u_star > mach_max * math.sqrt(gamma * p_star / r_star):
        # the match lies beyond choking: hold the upstream side at the critical Mach
        p_star = _root_decreasing(_RES_MACH, p_star, p_rest,
                                  rl, ul, pl, rr, ur, pr, phl, phr, mach_max, gamma)
        fl, r_star = _pressure_function(p_star, rl, pl, gamma)
        u_star = ul - fl
        status = 1
    if u_star - math.sqrt(gamma * p_star / r_star) > 1e-12 * math.sqrt(gamma * pl / rl):
        status = 2
    r2, u2, p2 = steady_map(r_star, u_star, p_star, phl, phr, gamma)
    return status, r_star, u_star, p_star, r2, u2, p2


@kernel
def well_balanced_fluxes(rl, ul, pl, phl, rr, ur, pr, phr, gamma):
    """Superficial fluxes on both sides of a stationary porosity jump.

    Parameters
    ----------
    rl, ul, pl, phl : float
        Primitive state and porosity on the left of the face.
    rr, ur, pr, phr : float
        The same on the right.
    gamma : float
        Ratio of specific heats.

    Returns
    -------
    tuple
        ``(status, fl0, fl1, fl2, fr0, fr1, fr2)``: superficial fluxes seen by
        the left and the right cell.  Mass and energy fluxes are identical on
        both sides by construction; the momentum fluxes differ by the integral
        of p dphi.  ``status`` 0 regular, 1 choked, 2 unsupported (supersonic).
    """
    if ul == 0.0 and ur == 0.0 and pl == pr:
        # gas at rest: the exact answer, so that rest is kept to the last bit
        return 0, 0.0, phl * pl, 0.0, 0.0, phr * pr, 0.0
    # Direction of the flow through the jump = sign of the standard star velocity:
    # u* > 0 iff the left wave still moves the gas rightwards at the pressure where
    # the right wave stops it (and vice versa).  Guess the upstream side first.
    forward = ul + ur >= 0.0
    for attempt in range(2):
        if forward:
            p_rest = _root_decreasing(_RES_ZERO_VELOCITY, 0.5 * pl, 2.0 * pl,
                                      rl, ul, pl, rr, ur, pr, phl, phr, 0.0, gamma)
            fr, _ = _pressure_function(p_rest, rr, pr, gamma)
            if ur + fr >= 0.0:
                break
        else:
            p_rest = _root_decreasing(_RES_ZERO_VELOCITY, 0.5 * pr, 2.0 * pr,
                                      rr, -ur, pr, rl, -ul, pl, phr, phl, 0.0, gamma)
            fl, _ = _pressure_function(p_rest, rl, pl, gamma)
            if ul - fl < 0.0:
                break
        forward = not forward
    if forward:
        status, r1, u1, p1, r2, u2, p2 = _face_states_forward(
            rl, ul, pl, phl, rr, ur, pr, phr, p_rest, gamma)
        fl0, fl1, fl2 = euler_flux(r1, u1, p1, gamma)
        mom_right = phr * (r2 * u2 * u2 + p2)
        return status, phl * fl0, phl * fl1, phl * fl2, phl * fl0, mom_right, phl * fl2
    # mirror x -> -x so that the flow goes left -> right, then mirror back
    status, r1, u1, p1, r2, u2, p2 = _face_states_forward(
        rr, -ur, pr, phr, rl, -ul, pl, phl, p_rest, gamma)
    f0, f1, f2 = euler_flux(r1, -u1, p1, gamma)
    mom_left = phl * (r2 * u2 * u2 + p2)
    return status, phr * f0, mom_left, phr * f2, phr * f0, phr * f1, phr * f2


@kernel
def naive_fluxes(code, rl, ul, pl, phl, rr, ur, pr, phr, gamma):
    """Superficial fluxes of the naive discretisation (see module docstring)."""
    g0, g1, g2 = riemann_flux(code, phl * rl, ul, phl * pl, phr * rr, ur, phr * pr, gamma)
    phf = 0.5 * (phl + phr)
    return 0, g0, g1 - pl * (phf - phl), g2, g0, g1 + pr * (phr - phf), g2
