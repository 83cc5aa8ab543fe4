"""Air as a calorically perfect gas: constants, viscosity [13] and shock states.

The shock relations are the textbook Rankine-Hugoniot relations for a normal
shock moving into gas at rest and for its head-on reflection from a rigid
end-wall. They give the two reference levels of the paper: the post-incident
pressure P2 and the rigid-wall reflected pressure (state 5 here, the paper's P6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "GAMMA",
    "R_AIR",
    "CP_AIR",
    "CV_AIR",
    "K_AIR",
    "PR",
    "viscosity",
    "sound_speed",
    "GasState",
    "normal_shock",
    "reflected_shock",
    "diaphragm_pressure_ratio",
    "shock_mach_from_ratio",
]

GAMMA = 1.4
"""Ratio of specific heats of air."""

R_AIR = 287.05
"""Specific gas constant of air, J/(kg K)."""

CP_AIR = GAMMA * R_AIR / (GAMMA - 1.0)
"""Specific heat at constant pressure, J/(kg K)."""

CV_AIR = R_AIR / (GAMMA - 1.0)
"""Specific heat at constant volume, J/(kg K)."""

K_AIR = 2.532e-2
"""Thermal conductivity of air used by the paper [13], W/(m K)."""


def viscosity(T):
    """Dynamic viscosity of air, power law [13] of the paper.

    Parameters
    ----------
    T : float or array_like
        Temperature in K.

    Returns
    -------
    float or numpy.ndarray
        ``1.71e-5 * (T / 273) ** 0.73`` in Pa s (same shape as `T`).
    """
    return 1.71e-5 * (np.asarray(T, dtype=float) / 273.0) ** 0.73


PR = float(CP_AIR * viscosity(293.0) / K_AIR)
"""Prandtl number cp*mu/k evaluated at 293 K with [13] (about 0.714)."""


def sound_speed(T, gamma: float = GAMMA, R: float = R_AIR):
    """Speed of sound ``sqrt(gamma R T)`` of a perfect gas.

    Parameters
    ----------
    T : float or array_like
        Temperature in K.
    gamma : float, optional
        Ratio of specific heats.
    R : float, optional
        Specific gas constant, J/(kg K).

    Returns
    -------
    float or numpy.ndarray
        Sound speed in m/s.
    """
    return np.sqrt(gamma * R * np.asarray(T, dtype=float))


@dataclass(frozen=True)
class GasState:
    """Uniform state of air.

    Attributes
    ----------
    p : float
        Absolute pressure, Pa.
    T : float
        Temperature, K.
    u : float
        Velocity, m/s. For :func:`normal_shock` this is the speed (magnitude)
        of the flow induced behind the shock; behind the reflected shock it is 0.
    """

    p: float
    T: float
    u: float = 0.0

    @property
    def rho(self) -> float:
        """Density ``p / (R T)``, kg/m3."""
        return self.p / (R_AIR * self.T)

    @property
    def a(self) -> float:
        """Speed of sound, m/s."""
        return float(sound_speed(self.T))


def _check_inputs(ms: float, p1: float, T1: float) -> None:
    # "not x > y" also rejects NaN.
    if not (math.isfinite(ms) and ms > 1.0):
        raise ValueError(f"ms (incident shock Mach number) must be finite and > 1, got {ms!r}")
    if not (math.isfinite(p1) and p1 > 0.0):
        raise ValueError(f"p1 (ambient pressure, Pa) must be finite and > 0, got {p1!r}")
    if not (math.isfinite(T1) and T1 > 0.0):
        raise ValueError(f"T1 (ambient temperature, K) must be finite and > 0, got {T1!r}")


def _shock_jump(m: float, gamma: float = GAMMA) -> tuple[float, float]:
    """Pressure and density ratios across a normal shock of relative Mach `m`."""
    p_ratio = 1.0 + 2.0 * gamma / (gamma + 1.0) * (m * m - 1.0)
    rho_ratio = (gamma + 1.0) * m * m / ((gamma - 1.0) * m * m + 2.0)
    return p_ratio, rho_ratio


def normal_shock(ms: float, p1: float = 1.0e5, T1: float = 293.0) -> GasState:
    """State behind a normal shock moving into air at rest.

    Parameters
    ----------
    ms : float
        Incident shock Mach number relative to the gas ahead, ``ms > 1``.
    p1 : float, optional
        Ambient (pre-shock) absolute pressure, Pa, ``> 0``.
    T1 : float, optional
        Ambient temperature, K, ``> 0``.

    Returns
    -------
    GasState
        State 2 in the laboratory frame. ``u`` is the positive magnitude of
        the induced flow velocity, directed like the shock.

    Raises
    ------
    ValueError
        If an input is outside its allowed range.

    Examples
    --------
    >>> s2 = normal_shock(1.3, 1.0e5, 293.0)
    >>> round(s2.p / 1.0e5, 3), round(s2.T, 1), round(s2.u, 1)
    (1.805, 348.9, 151.8)
    """
    ms, p1, T1 = float(ms), float(p1), float(T1)
    _check_inputs(ms, p1, T1)
    p_ratio, rho_ratio = _shock_jump(ms)
    w = ms * float(sound_speed(T1))
    # Mass conservation in the shock frame: rho1 W = rho2 (W - u2).
    u2 = w * (1.0 - 1.0 / rho_ratio)
    return GasState(p=p1 * p_ratio, T=T1 * p_ratio / rho_ratio, u=u2)


def reflected_shock(
    ms: float, p1: float = 1.0e5, T1: float = 293.0
) -> tuple[GasState, float, float]:
    """Head-on reflection of a normal shock from a rigid end-wall.

    The reflected shock moves into state 2 (flowing towards the wall at
    ``u2``) and brings the gas to rest. Its Mach number relative to state 2
    satisfies the standard relation

    ``M_R / (M_R**2 - 1) = M_s / (M_s**2 - 1) * sqrt(1 + 2 (g-1)/(g+1)**2 (M_s**2 - 1)(g + 1/M_s**2))``

    which is a quadratic in ``M_R``; its root larger than 1 is taken.

    Parameters
    ----------
    ms : float
        Incident shock Mach number, ``ms > 1``.
    p1 : float, optional
        Ambient absolute pressure, Pa, ``> 0``.
    T1 : float, optional
        Ambient temperature, K, ``> 0``.

    Returns
    -------
    state5 : GasState
        Gas at rest behind the reflected shock (``p5`` is the paper's P6).
    speed : float
        Speed of the reflected shock in the laboratory (wall) frame, m/s,
        positive (away from the wall).
    m_r : float
        Reflected shock Mach number relative to the incoming state-2 gas.

    Raises
    ------
    ValueError
        If an input is outside its allowed range.
    """
    g = GAMMA
    s2 = normal_shock(ms, p1, T1)
    ms = float(ms)
    c = ms / (ms * ms - 1.0) * math.sqrt(
        1.0 + 2.0 * (g - 1.0) / (g + 1.0) ** 2 * (ms * ms - 1.0) * (g + 1.0 / (ms * ms))
    )
    # c M^2 - M - c = 0, positive root (> 1 for any c > 0).
    m_r = (1.0 + math.sqrt(1.0 + 4.0 * c * c)) / (2.0 * c)
    p_ratio, rho_ratio = _shock_jump(m_r)
    speed = m_r * s2.a - s2.u
    state5 = GasState(p=s2.p * p_ratio, T=s2.T * p_ratio / rho_ratio, u=0.0)
    return state5, speed, m_r


def diaphragm_pressure_ratio(ms: float, T1: float = 293.0, T4: float | None = None,
                             gamma: float = GAMMA) -> float:
    """Driver-to-channel pressure ratio p4/p1 that gives the shock Mach number ``ms``.

    The ideal shock-tube relation (same gas on both sides, inviscid, instant
    diaphragm opening, planar shock; e.g. Anderson, *Modern Compressible
    Flow*, eq. 7.94):

    ``p4/p1 = p2/p1 * [1 - (g-1)/(g+1) (a1/a4) (ms - 1/ms)]^(-2g/(g-1))``.

    Parameters
    ----------
    ms : float
        Incident shock Mach number, ``ms > 1``.
    T1 : float, optional
        Channel gas temperature, K.
    T4 : float, optional
        Driver gas temperature, K (default ``T1``).
    gamma : float, optional
        Ratio of specific heats of both gases.

    Returns
    -------
    float
        p4/p1.

    Raises
    ------
    ValueError
        If ``ms`` cannot be reached by any driver pressure with this sound-speed
        ratio (the bracket is not positive).

    Examples
    --------
    >>> round(diaphragm_pressure_ratio(1.3), 3)
    3.452
    """
    ms = float(ms)
    _check_inputs(ms, 1.0, T1)
    T4 = T1 if T4 is None else float(T4)
    a_ratio = math.sqrt(T1 / T4)
    p21, _ = _shock_jump(ms, gamma)
    bracket = 1.0 - (gamma - 1.0) / (gamma + 1.0) * a_ratio * (ms - 1.0 / ms)
    if not bracket > 0.0:
        raise ValueError(f"ms = {ms} is beyond the limit of an ideal shock tube with "
                         f"a4/a1 = {1.0 / a_ratio:.4g}")
    return p21 * bracket ** (-2.0 * gamma / (gamma - 1.0))


def shock_mach_from_ratio(p41: float, T1: float = 293.0, T4: float | None = None,
                          gamma: float = GAMMA) -> float:
    """Inverse of :func:`diaphragm_pressure_ratio`: the ideal Ms of a pressure ratio.

    Parameters
    ----------
    p41 : float
        Driver-to-channel pressure ratio, ``> 1``.
    T1, T4, gamma : float, optional
        As in :func:`diaphragm_pressure_ratio`.

    Returns
    -------
    float
        Incident shock Mach number (bisection to 1e-12 relative).

    Examples
    --------
    >>> round(shock_mach_from_ratio(5.5), 3)   # 0.55 MPa (absolute) into 1 bar
    1.43
    """
    if not (math.isfinite(p41) and p41 > 1.0):
        raise ValueError(f"p41 must be finite and > 1, got {p41!r}")
    T4 = T1 if T4 is None else float(T4)
    lo = 1.0 + 1e-12
    # the largest reachable Ms (bracket -> 0), then bisection below it
    a = (gamma - 1.0) / (gamma + 1.0) * math.sqrt(T1 / T4)
    hi = (1.0 / a + math.sqrt(1.0 / a ** 2 + 4.0)) / 2.0 * (1.0 - 1e-12)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if diaphragm_pressure_ratio(mid, T1, T4, gamma) < p41:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * mid:
            break
    return 0.5 * (lo + hi)
