"""Slope limiters and the MUSCL-Hancock predictor in primitive variables."""

from ._jit import inline_kernel

MINMOD = 0
VANLEER = 1
MC = 2
SUPERBEE = 3
LIMITER_CODES = {"minmod": MINMOD, "vanleer": VANLEER, "mc": MC, "superbee": SUPERBEE}


@inline_kernel
def limited_slope(code, a, b):
    """Limited slope from the backward difference ``a`` and the forward one ``b``.

    All four limiters are TVD (inside Sweby's region) and return 0 at extrema.
    Written with selects, not branches (all four are computed, one is kept),
    so that the reconstruction loop vectorises; the 0/0 of van Leer at a flat
    point is never selected.
    """
    extremum = a * b <= 0.0
    s = 1.0 if a > 0.0 else -1.0
    a = abs(a)
    b = abs(b)
    minmod = min(a, b)
    vanleer = 2.0 * a * b / (a + b)
    mc = min(2.0 * minmod, 0.5 * (a + b))
    superbee = max(min(2.0 * a, b), min(a, 2.0 * b))
    slope = (minmod if code == MINMOD else vanleer if code == VANLEER
             else mc if code == MC else superbee)
    return 0.0 if extremum else s * slope


@inline_kernel
def hancock_predictor(r, u, p, dr, du, dp, half_dt_dx, gamma):
    """Face values of a cell after the MUSCL-Hancock half-step.

    Parameters
    ----------
    r, u, p : float
        Cell-average primitive state.
    dr, du, dp : float
        Limited slopes (differences per cell).
    half_dt_dx : float
        ``0.5 * dt / dx``.
    gamma : float
        Ratio of specific heats.

    Returns
    -------
    tuple
        ``(rL, uL, pL, rR, uR, pR)``: the evolved values at the cell's left and
        right faces (primitive form of the Euler equations, A(W) dW).
    """
    cr = half_dt_dx * (u * dr + r * du)
    cu = half_dt_dx * (u * du + dp / r)
    cp = half_dt_dx * (gamma * p * du + u * dp)
    return (r - 0.5 * dr - cr, u - 0.5 * du - cu, p - 0.5 * dp - cp,
            r + 0.5 * dr - cr, u + 0.5 * du - cu, p + 0.5 * dp - cp)
