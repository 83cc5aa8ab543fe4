"""Calorically perfect gases: air's constants and viscosity [13], gas presets, shock states.

The shock relations are the textbook Rankine-Hugoniot relations for a normal
shock moving into gas at rest and for its head-on reflection from a rigid
end-wall. They give the two reference levels of the paper: the post-incident
pressure P2 and the rigid-wall reflected pressure (state 5 here, the paper's P6).
They take the gas's ratio of specific heats and gas constant (default: air).

:class:`GasProperties` holds one gas (gamma, R, a viscosity law, a constant
thermal conductivity); :data:`GAS_PRESETS` names air (the paper's constants,
the default), nitrogen, argon, helium and carbon dioxide, each constant with
its source in :data:`PRESET_SOURCES`.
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
    "GasProperties",
    "GAS_PRESETS",
    "PRESET_SOURCES",
    "VISCOSITY_LAWS",
    "AIR",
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
    """Uniform state of a perfect gas (default air).

    Attributes
    ----------
    p : float
        Absolute pressure, Pa.
    T : float
        Temperature, K.
    u : float
        Velocity, m/s. For :func:`normal_shock` this is the speed (magnitude)
        of the flow induced behind the shock; behind the reflected shock it is 0.
    gamma, R : float
        Ratio of specific heats and gas constant, J/(kg K) (default air).
    """

    p: float
    T: float
    u: float = 0.0
    gamma: float = GAMMA
    R: float = R_AIR

    @property
    def rho(self) -> float:
        """Density ``p / (R T)``, kg/m3."""
        return self.p / (self.R * self.T)

    @property
    def a(self) -> float:
        """Speed of sound, m/s."""
        return float(sound_speed(self.T, self.gamma, self.R))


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


def normal_shock(ms: float, p1: float = 1.0e5, T1: float = 293.0, gamma: float = GAMMA,
                 R: float = R_AIR) -> GasState:
    """State behind a normal shock moving into a perfect gas at rest (default air).

    Parameters
    ----------
    ms : float
        Incident shock Mach number relative to the gas ahead, ``ms > 1``.
    p1 : float, optional
        Ambient (pre-shock) absolute pressure, Pa, ``> 0``.
    T1 : float, optional
        Ambient temperature, K, ``> 0``.
    gamma, R : float, optional
        Ratio of specific heats and gas constant, J/(kg K) (default air).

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
    p_ratio, rho_ratio = _shock_jump(ms, gamma)
    w = ms * float(sound_speed(T1, gamma, R))
    # Mass conservation in the shock frame: rho1 W = rho2 (W - u2).
    u2 = w * (1.0 - 1.0 / rho_ratio)
    return GasState(p=p1 * p_ratio, T=T1 * p_ratio / rho_ratio, u=u2, gamma=gamma, R=R)


def reflected_shock(
    ms: float, p1: float = 1.0e5, T1: float = 293.0, gamma: float = GAMMA, R: float = R_AIR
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
    gamma, R : float, optional
        Ratio of specific heats and gas constant, J/(kg K) (default air).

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
    g = gamma
    s2 = normal_shock(ms, p1, T1, gamma, R)
    ms = float(ms)
    c = ms / (ms * ms - 1.0) * math.sqrt(
        1.0 + 2.0 * (g - 1.0) / (g + 1.0) ** 2 * (ms * ms - 1.0) * (g + 1.0 / (ms * ms))
    )
    # c M^2 - M - c = 0, positive root (> 1 for any c > 0).
    m_r = (1.0 + math.sqrt(1.0 + 4.0 * c * c)) / (2.0 * c)
    p_ratio, rho_ratio = _shock_jump(m_r, g)
    speed = m_r * s2.a - s2.u
    state5 = GasState(p=s2.p * p_ratio, T=s2.T * p_ratio / rho_ratio, u=0.0, gamma=g, R=R)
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


# ------------------------------------------------------------------ gas presets
VISCOSITY_LAWS = ("power", "sutherland")
"""Viscosity laws: ``power`` mu_ref (T/T_ref)^n; ``sutherland`` mu_ref (T/T_ref)^1.5 (T_ref+S)/(T+S)."""

R_UNIVERSAL = 8.314462618
"""Molar gas constant, J/(mol K) (CODATA 2018, exact)."""


@dataclass(frozen=True)
class GasProperties:
    """A calorically perfect gas with its transport properties.

    Attributes
    ----------
    name : str
        Preset name (or ``custom``).
    gamma : float
        Ratio of specific heats.
    R : float
        Specific gas constant, J/(kg K).
    viscosity_law : {"power", "sutherland"}
        Temperature law of the dynamic viscosity.
    mu_ref : float
        Viscosity at ``T_ref``, Pa s.
    T_ref : float
        Reference temperature of the law, K.
    mu_exponent : float
        Exponent n of the power law (unused by Sutherland's law).
    sutherland_S : float
        Sutherland constant S, K (unused by the power law).
    k : float
        Thermal conductivity, W/(m K), constant (as the paper's [13] for air).
    """

    name: str
    gamma: float
    R: float
    viscosity_law: str
    mu_ref: float
    T_ref: float
    mu_exponent: float
    sutherland_S: float
    k: float

    @property
    def cp(self) -> float:
        """Specific heat at constant pressure, J/(kg K)."""
        return self.gamma * self.R / (self.gamma - 1.0)

    def viscosity(self, T):
        """Dynamic viscosity (Pa s) at temperature(s) ``T`` (K) by the gas's law."""
        T = np.asarray(T, dtype=float)
        if self.viscosity_law == "power":
            return self.mu_ref * (T / self.T_ref) ** self.mu_exponent
        S = self.sutherland_S
        return self.mu_ref * (T / self.T_ref) ** 1.5 * (self.T_ref + S) / (T + S)

    def prandtl(self, T) -> float:
        """Prandtl number cp mu(T) / k at temperature ``T`` (K)."""
        return float(self.cp * self.viscosity(T) / self.k)

    def kernel_viscosity(self) -> tuple:
        """Viscosity law as the kernels take it: (law code, ln mu_ref, T_ref, n, S).

        Law codes are those of :mod:`shockbed.numerics.sources` (0 power, 1 Sutherland).
        """
        return (VISCOSITY_LAWS.index(self.viscosity_law), math.log(self.mu_ref),
                float(self.T_ref), float(self.mu_exponent), float(self.sutherland_S))


def _preset(name, molar_mass_g, gamma, law, mu_ref, T_ref, n_or_S, k):
    return GasProperties(name, gamma, R_UNIVERSAL / (molar_mass_g * 1e-3), law, mu_ref, T_ref,
                         n_or_S if law == "power" else 0.0,
                         n_or_S if law == "sutherland" else 0.0, k)


_CP_CO2_300K = 851.0    # J/(kg K), CO2 at 300 K (Incropera & DeWitt, table A.4)
_R_CO2 = R_UNIVERSAL / 44.0095e-3

#: the named gases; air is the paper's (its constants are those the model always used)
GAS_PRESETS = {
    "air": GasProperties("air", GAMMA, R_AIR, "power", 1.71e-5, 273.0, 0.73, 0.0, K_AIR),
    "nitrogen": _preset("nitrogen", 28.0134, 1.4, "sutherland", 1.663e-5, 273.0, 107.0, 25.9e-3),
    "argon": _preset("argon", 39.948, 5.0 / 3.0, "sutherland", 2.125e-5, 273.0, 144.0, 17.7e-3),
    "helium": _preset("helium", 4.002602, 5.0 / 3.0, "sutherland", 1.9e-5, 273.0, 79.4, 152e-3),
    "co2": _preset("co2", 44.0095, _CP_CO2_300K / (_CP_CO2_300K - _R_CO2), "sutherland",
                   1.370e-5, 273.0, 222.0, 16.55e-3),
}

#: where each preset constant comes from (the docs print this table)
PRESET_SOURCES = {
    "air": {"gamma": "1.4, the paper (section 3)", "R": "287.05 J/(kg K), the paper's air",
            "viscosity": "power law [13] of the paper: 1.71e-5 (T/273)^0.73 Pa s",
            "k": "2.532e-2 W/(m K), [13] of the paper"},
    "nitrogen": {"gamma": "1.4 (diatomic, rigid rotor)",
                 "R": "R_u / M, M = 28.0134 g/mol (IUPAC), R_u = 8.314462618 J/(mol K) (CODATA 2018)",
                 "viscosity": "Sutherland, mu0 = 1.663e-5 Pa s at 273 K, S = 107 K "
                              "(White, Viscous Fluid Flow, table of Sutherland constants)",
                 "k": "25.9e-3 W/(m K) at 300 K (Incropera & DeWitt, Fundamentals of Heat and "
                      "Mass Transfer, table A.4)"},
    "argon": {"gamma": "5/3 (monatomic)", "R": "R_u / M, M = 39.948 g/mol (IUPAC)",
              "viscosity": "Sutherland, mu0 = 2.125e-5 Pa s at 273 K, S = 144 K (White, "
                           "Viscous Fluid Flow)",
              "k": "17.7e-3 W/(m K) at 300 K, 0.1 MPa (NIST Chemistry WebBook, Lemmon & "
                   "Jacobsen 2004 correlation)"},
    "helium": {"gamma": "5/3 (monatomic)", "R": "R_u / M, M = 4.002602 g/mol (IUPAC)",
               "viscosity": "Sutherland, mu0 = 1.9e-5 Pa s at 273 K, S = 79.4 K (tabulation "
                            "of Sutherland constants in Wikipedia 'Viscosity', after Tan 2014, "
                            "Air Pollution and Greenhouse Gases)",
               "k": "152e-3 W/(m K) at 300 K (Incropera & DeWitt, table A.4)"},
    "co2": {"gamma": "cp / (cp - R) with cp = 851 J/(kg K) at 300 K (Incropera & DeWitt, "
                     "table A.4): 1.285; CO2's cp rises with T, a perfect gas is an approximation",
            "R": "R_u / M, M = 44.0095 g/mol (IUPAC)",
            "viscosity": "Sutherland, mu0 = 1.370e-5 Pa s at 273 K, S = 222 K (White, "
                         "Viscous Fluid Flow)",
            "k": "16.55e-3 W/(m K) at 300 K (Incropera & DeWitt, table A.4)"},
}

AIR = GAS_PRESETS["air"]
"""The paper's air: gamma 1.4, R 287.05, viscosity [13], k [13]."""
