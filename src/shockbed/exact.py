"""Analytic references for verification.

- The exact Riemann solution of the ideal-gas Euler equations, following the
  method of Toro, *Riemann Solvers and Numerical Methods for Fluid Dynamics*,
  ch. 4: Newton iteration on the star pressure with the shock / rarefaction
  pressure functions, then sampling of the self-similar solution.
- Linearised isothermal filtration (Darcy + mass conservation) into a
  semi-infinite porous layer after a pressure step.

States are tuples ``W = (rho, u, p)``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    "star_state",
    "sample",
    "riemann_profile",
    "darcy_filtration",
    "filtration_diffusivity",
]


def _check_state(W, side: str) -> tuple[float, float, float]:
    rho, u, p = (float(v) for v in W)
    if not (rho > 0.0 and p > 0.0 and math.isfinite(rho) and math.isfinite(p) and math.isfinite(u)):
        raise ValueError(f"{side} state must have finite rho > 0 and p > 0, got {tuple(W)!r}")
    return rho, u, p


def _pressure_function(p, rho_k, p_k, a_k, gamma):
    """Toro's f_K(p) and its derivative: velocity jump across the K wave."""
    if p > p_k:  # shock (Rankine-Hugoniot)
        A = 2.0 / ((gamma + 1.0) * rho_k)
        B = (gamma - 1.0) / (gamma + 1.0) * p_k
        q = math.sqrt(A / (p + B))
        return (p - p_k) * q, q * (1.0 - 0.5 * (p - p_k) / (p + B))
    # rarefaction (isentropic)
    e = (gamma - 1.0) / (2.0 * gamma)
    f = 2.0 * a_k / (gamma - 1.0) * ((p / p_k) ** e - 1.0)
    df = (p / p_k) ** (-(gamma + 1.0) / (2.0 * gamma)) / (rho_k * a_k)
    return f, df


def _initial_guess(rl, ul, pl, al, rr, ur, pr, ar, gamma):
    """Toro's adaptive guess: PVRS, else two-rarefaction or two-shock."""
    p_pv = max(0.5 * (pl + pr) - 0.125 * (ur - ul) * (rl + rr) * (al + ar), 1e-300)
    p_min, p_max = min(pl, pr), max(pl, pr)
    if p_max / p_min <= 2.0 and p_min <= p_pv <= p_max:
        return p_pv
    if p_pv < p_min:
        e = (gamma - 1.0) / (2.0 * gamma)
        num = al + ar - 0.5 * (gamma - 1.0) * (ur - ul)
        return (num / (al / pl**e + ar / pr**e)) ** (1.0 / e)
    gl = math.sqrt(2.0 / ((gamma + 1.0) * rl) / (p_pv + (gamma - 1.0) / (gamma + 1.0) * pl))
    gr = math.sqrt(2.0 / ((gamma + 1.0) * rr) / (p_pv + (gamma - 1.0) / (gamma + 1.0) * pr))
    return max((gl * pl + gr * pr - (ur - ul)) / (gl + gr), 1e-300)


def star_state(WL, WR, gamma: float = 1.4, tol: float = 1e-12, max_iter: int = 100):
    """Pressure and velocity in the star region of a Riemann problem.

    Parameters
    ----------
    WL, WR : tuple of float
        Left and right states ``(rho, u, p)``, ``rho > 0``, ``p > 0``.
    gamma : float, optional
        Ratio of specific heats, ``> 1``.
    tol : float, optional
        Relative change of p* at which the Newton iteration stops.
    max_iter : int, optional
        Maximum number of Newton iterations.

    Returns
    -------
    p_star, u_star : float
        Star-region pressure and velocity.

    Raises
    ------
    ValueError
        If a state is not physical, or the data generate vacuum
        (``2 (aL + aR) / (gamma - 1) <= uR - uL``).
    RuntimeError
        If Newton's method does not converge.
    """
    if not gamma > 1.0:
        raise ValueError(f"gamma must be > 1, got {gamma!r}")
    rl, ul, pl = _check_state(WL, "left")
    rr, ur, pr = _check_state(WR, "right")
    al, ar = math.sqrt(gamma * pl / rl), math.sqrt(gamma * pr / rr)
    if 2.0 * (al + ar) / (gamma - 1.0) <= ur - ul:
        raise ValueError(
            "initial data generate vacuum (pressure positivity condition violated): "
            f"2(aL+aR)/(gamma-1) = {2.0 * (al + ar) / (gamma - 1.0):.6g} <= uR - uL = {ur - ul:.6g}"
        )
    p = _initial_guess(rl, ul, pl, al, rr, ur, pr, ar, gamma)
    du = ur - ul
    for _ in range(max_iter):
        fl, dfl = _pressure_function(p, rl, pl, al, gamma)
        fr, dfr = _pressure_function(p, rr, pr, ar, gamma)
        p_new = p - (fl + fr + du) / (dfl + dfr)
        if p_new <= 0.0:  # stay positive; the solution exists (no vacuum)
            p_new = 0.5 * p
        change = 2.0 * abs(p_new - p) / (p_new + p)
        p = p_new
        if change < tol:
            break
    else:
        raise RuntimeError(f"Newton iteration for p* did not converge in {max_iter} iterations")
    fl, _ = _pressure_function(p, rl, pl, al, gamma)
    fr, _ = _pressure_function(p, rr, pr, ar, gamma)
    return p, 0.5 * (ul + ur) + 0.5 * (fr - fl)


def _sample_side(s, rho_k, u_k, p_k, p_star, u_star, gamma, sign):
    """Solution on one side of the contact; `sign` = -1 for left, +1 for right.

    Works in the frame mirrored so that the K wave always travels in -sign
    direction relative to the gas; returns arrays for all `s`, to be selected.
    """
    g = gamma
    a_k = math.sqrt(g * p_k / rho_k)
    # Mirror the right side onto a left problem: u -> -u, s -> -s.
    uk, us, ss = -sign * u_k, -sign * u_star, -sign * s
    ratio = p_star / p_k
    rho = np.empty_like(s)
    u = np.empty_like(s)
    p = np.empty_like(s)
    if p_star > p_k:  # shock
        rho_star = rho_k * (ratio + (g - 1.0) / (g + 1.0)) / ((g - 1.0) / (g + 1.0) * ratio + 1.0)
        speed = uk - a_k * math.sqrt((g + 1.0) / (2.0 * g) * ratio + (g - 1.0) / (2.0 * g))
        ahead = ss < speed
        rho[:] = np.where(ahead, rho_k, rho_star)
        u[:] = np.where(ahead, uk, us)
        p[:] = np.where(ahead, p_k, p_star)
    else:  # rarefaction fan between head and tail
        rho_star = rho_k * ratio ** (1.0 / g)
        a_star = a_k * ratio ** ((g - 1.0) / (2.0 * g))
        head, tail = uk - a_k, us - a_star
        c = 2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * a_k) * (uk - ss)
        c = np.clip(c, 0.0, None)
        rho[:] = np.where(ss < head, rho_k, np.where(ss > tail, rho_star, rho_k * c ** (2.0 / (g - 1.0))))
        u[:] = np.where(
            ss < head, uk, np.where(ss > tail, us, 2.0 / (g + 1.0) * (a_k + 0.5 * (g - 1.0) * uk + ss))
        )
        p[:] = np.where(ss < head, p_k, np.where(ss > tail, p_star, p_k * c ** (2.0 * g / (g - 1.0))))
    return rho, -sign * u, p


def sample(WL, WR, x_over_t, gamma: float = 1.4):
    """Exact solution of the Riemann problem at similarity coordinates.

    Parameters
    ----------
    WL, WR : tuple of float
        Left and right states ``(rho, u, p)``.
    x_over_t : float or array_like
        Similarity coordinate ``(x - x0) / t`` (m/s for SI data).
    gamma : float, optional
        Ratio of specific heats.

    Returns
    -------
    rho, u, p : numpy.ndarray
        Arrays with the shape of `x_over_t`.

    Raises
    ------
    ValueError
        See :func:`star_state`.
    """
    p_star, u_star = star_state(WL, WR, gamma)
    s = np.asarray(x_over_t, dtype=float)
    shape = s.shape
    s = np.atleast_1d(s).ravel()
    left = s <= u_star
    rl, ul, pl = (float(v) for v in WL)
    rr, ur, pr = (float(v) for v in WR)
    lo = _sample_side(s, rl, ul, pl, p_star, u_star, gamma, -1.0)
    hi = _sample_side(s, rr, ur, pr, p_star, u_star, gamma, +1.0)
    out = tuple(np.where(left, a, b).reshape(shape) for a, b in zip(lo, hi))
    return out


def riemann_profile(WL, WR, x, t: float, x0: float = 0.0, gamma: float = 1.4):
    """Exact Riemann solution on a grid at time `t` (convenience wrapper).

    Parameters
    ----------
    WL, WR : tuple of float
        States ``(rho, u, p)`` initially left and right of `x0`.
    x : array_like
        Positions.
    t : float
        Time, ``> 0``.
    x0 : float, optional
        Initial position of the discontinuity.
    gamma : float, optional
        Ratio of specific heats.

    Returns
    -------
    rho, u, p : numpy.ndarray
    """
    if not t > 0.0:
        raise ValueError(f"t must be > 0, got {t!r}")
    return sample(WL, WR, (np.asarray(x, dtype=float) - x0) / t, gamma)


def filtration_diffusivity(f_m2, p0, eps, mu):
    """Diffusivity of linearised isothermal filtration, ``f p0 / (eps mu)``.

    Parameters
    ----------
    f_m2 : float
        Permeability, m2.
    p0 : float
        Reference absolute pressure, Pa.
    eps : float
        Porosity, ``0 < eps <= 1``.
    mu : float
        Gas viscosity, Pa s.

    Returns
    -------
    float
        Diffusivity, m2/s.
    """
    for name, v in (("f_m2", f_m2), ("p0", p0), ("mu", mu)):
        if not v > 0.0:
            raise ValueError(f"{name} must be > 0, got {v!r}")
    if not 0.0 < eps <= 1.0:
        raise ValueError(f"eps must be in (0, 1], got {eps!r}")
    return f_m2 * p0 / (eps * mu)


_erfc = np.frompyfunc(math.erfc, 1, 1)


def darcy_filtration(x, t, p0, dp, D):
    """Pressure in a semi-infinite porous layer after a pressure step at its face.

    Darcy's law ``U = -(f/mu) dp/dx`` (U the superficial velocity) with mass
    conservation ``eps d(rho)/dt + d(rho U)/dx = 0`` and an isothermal gas
    (``rho`` proportional to ``p``) gives ``eps dp/dt = (f/mu) d/dx(p dp/dx)``.
    Linearised about ``p0`` this is the heat equation with
    ``D = f p0 / (eps mu)`` (:func:`filtration_diffusivity`); for a step
    ``p0 -> p0 + dp`` held at ``x = 0`` from ``t = 0``:

    ``p(x, t) = p0 + dp * erfc(x / (2 sqrt(D t)))``.

    This holds when

    - the drag relaxation time ``rho f / (eps mu)`` has passed (gas inertia
      and the Forchheimer term are negligible: Darcy regime, small Re_p);
    - ``dp << p0`` (linearisation; the error is of order dp/p0);
    - the gas stays isothermal (fast heat exchange with a solid of much
      larger heat capacity); for adiabatic gas use ``gamma * p0`` instead;
    - the layer is effectively semi-infinite: ``t << L**2 / D``.

    Here `x` is the depth measured from the loaded face of the layer, not
    the distance from the end-wall used elsewhere in shockbed.

    Parameters
    ----------
    x : float or array_like
        Depth into the layer from the loaded face, m, ``>= 0``.
    t : float or array_like
        Time since the step, s, ``>= 0`` (broadcast with `x`).
    p0 : float
        Initial pressure, Pa.
    dp : float
        Pressure step at the face, Pa.
    D : float
        Filtration diffusivity, m2/s, ``> 0``.

    Returns
    -------
    numpy.ndarray or float
        Pressure, Pa. At ``t = 0`` it is ``p0`` inside and ``p0 + dp`` at ``x = 0``.
    """
    if not D > 0.0:
        raise ValueError(f"D (diffusivity) must be > 0, got {D!r}")
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
    if np.any(x < 0.0) or np.any(t < 0.0):
        raise ValueError("x and t must be >= 0")
    with np.errstate(divide="ignore", invalid="ignore"):
        eta = np.where(t > 0.0, x / (2.0 * np.sqrt(D * np.where(t > 0.0, t, 1.0))), np.inf)
    eta = np.where(x == 0.0, 0.0, eta)  # the face itself is at p0 + dp for all t >= 0
    p = p0 + dp * np.asarray(_erfc(eta), dtype=float)
    return p if p.ndim else float(p)
