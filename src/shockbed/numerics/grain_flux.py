"""``numerics.grain_flux = 'continuous'`` (issue 18): the grains' fluxes without the switch at phi0.

The default, Lax-Friedrichs (:func:`.grains.grain_fluxes`), takes each face's speed
from its own states, |v| + c(phi) with c = 0 when loose: the speed jumps by c_s when a
face state crosses the reference packing phi0.  At a free top whose surface sinks by U
into its cell (a packing deficit phi0 U / dx there, zero stress) that jump moves a slug
of packing in one step, a pressure pulse gamma p0 dphi / eps in the gas; the momentum's
and energy's dissipations switch the same way; and the upwind surface flux passes the
grains of a sunken surface cell as soon as they move up, seeding a cloud above a bed
whose surface never reached the face.  On the exact linear poroelastic column
(``tests/test_schanz_cheng.py``) the wall's pressure then carries pulses that do not
shrink with the grid.  This pass, after :func:`.grains.grain_fluxes`, replaces the
fluxes of the faces between two occupied cells (:func:`_lf_continuous`) and of free
surfaces (:func:`surface_speed`); walls, the grid, the far end and the faces the
friction holds keep the default's.  A module and a pass of its own, so that the
default's compiled code stays bit for bit.  Both skeleton laws: the plastic law's
interior faces take each state's stress and energy on its own branch
(:func:`_lf_continuous_law`).  See docs/deformable.md, "Free top: the causes and the
fix".
"""

from ._jit import inline_kernel, kernel
from .finite_volume import NG
from .grains import (PHI_VOID, _upwind, elastic_energy, face_top, law_compression_speed,
                     law_energy, law_stress, signal_speed, store_face, stress)

#: ``numerics.grain_flux``: 0, the Lax-Friedrichs scheme of sessions 1-4, is the default
GRAIN_FLUX_CODES = {"lax_friedrichs": 0, "continuous": 1}


@inline_kernel
def _lf_continuous(al, bl, ar, br, rho_p, phi0, phi_max, modulus, wave_speed):
    """Interior fluxes of ``numerics.grain_flux = 'continuous'`` (elastic law): central
    fluxes minus a dissipation continuous in the face states across phi0.

    Volume: D0 = max|v| [phi] / 2 + [sigma] / (2 rho_p c) ([.] the jump right - left, c
    the compression speed at the denser state, :func:`signal_speed`, never 0): on a
    compressed face of the linear law Lax-Friedrichs' (|v| + c) [phi] / 2, and blind to a
    packing jump between zero-stress states (a loose or partly filled cell beside one at
    phi0).  Momentum: D1 = rho_p (v D0 + phi_lo s [v] / 2), s = max|v| + c, phi_lo the
    looser state's packing (the mass D0 moves carries the mean velocity; the velocity's own
    diffusion, which so changes a cell's velocity by at most (dt/dx) s [v] / 2 per face:
    with the mean packing a trace of grains beside a dense cell overshot by phi_mean /
    phi_trace, docs/deformable.md).  Energy: D2 = w_phi D0 + v D1 with w_phi = dE_s/dphi =
    -rho_p v^2 / 2 + (E_el + sigma) / phi, means of the two states, so that the grains'
    mechanical energy the face removes, [w] . D = D0 [dE_el/dphi] + rho_p phi_lo s [v]^2 /
    2, is >= 0 (E_el convex).  Lax-Friedrichs' own speed jumps from |v| to |v| + c_s when a
    face state crosses phi0 and multiplies a jump of phi0 U / dx beside a free surface sunk
    by U into its cell: a slug of packing moved in one step, a pressure pulse gamma p0 dphi
    / eps in the gas (docs/deformable.md, "Free top").
    """
    sl = stress(al, phi0, phi_max, modulus)
    sr = stress(ar, phi0, phi_max, modulus)
    c = signal_speed(max(al, ar), phi0, phi_max, wave_speed)
    xl = elastic_energy(al, phi0, phi_max, modulus)
    xr = elastic_energy(ar, phi0, phi_max, modulus)
    return _continuous_of(al, bl, ar, br, sl, sr, c, xl, xr, rho_p)


@inline_kernel
def _continuous_of(al, bl, ar, br, sl, sr, c, xl, xr, rho_p):
    """The fluxes of :func:`_lf_continuous` from the face states, their stresses ``sl``,
    ``sr`` and elastic energies ``xl``, ``xr``, and the compression speed ``c``: one
    formula for both laws."""
    vm = max(abs(bl), abs(br))
    el = rho_p * al * 0.5 * bl * bl + xl
    er = rho_p * ar * 0.5 * br * br + xr
    vbar = 0.5 * (bl + br)
    d0 = 0.5 * vm * (ar - al) + (sr - sl) / (2.0 * rho_p * c)
    # the velocity's diffusion at the looser packing: at the mean, a trace of grains beside
    # a dense cell took phi_mean / phi_trace times its share of momentum in one step
    d1 = rho_p * (vbar * d0 + min(al, ar) * 0.5 * (vm + c) * (br - bl))
    wl = -0.5 * rho_p * bl * bl + (xl + sl) / al
    wr = -0.5 * rho_p * br * br + (xr + sr) / ar
    d2 = 0.5 * (wl + wr) * d0 + vbar * d1
    g0 = 0.5 * (al * bl + ar * br) - d0
    g1 = 0.5 * (rho_p * al * bl * bl + sl + rho_p * ar * br * br + sr) - d1
    g2 = 0.5 * (bl * (el + sl) + br * (er + sr)) - d2
    return g0, g1, g2


@kernel
def _lf_continuous_law(al, bl, ar, br, ml_, mr_, rho_p, phi0, phi_max, modulus, wave_speed,
                       ratio):
    """:func:`_lf_continuous` of the plastic law (``ml_``, ``mr_``: the states' largest
    packings, :func:`.grains.face_top`), compiled once and called, as :func:`.grains._lf_law`.

    Each state's stress and recoverable energy are those of its own branch; the compression
    speed is the faster of the two states' (:func:`.grains.law_compression_speed`), so that
    on a face whose states lie on one line of slope M (the loading curve near phi0, or one
    unloading line) the volume's dissipation is Lax-Friedrichs' (|v| + sqrt(M / rho_p)) [phi] / 2 as
    in the elastic law, and between two zero-stress states (loose, or unloaded to their
    permanent compaction phi_z) it is blind to the packing jump: a compacted bed of
    nonuniform phi_z stays at rest.
    """
    sl = law_stress(al, ml_, phi0, phi_max, modulus, ratio)
    sr = law_stress(ar, mr_, phi0, phi_max, modulus, ratio)
    c = max(law_compression_speed(al, ml_, phi0, phi_max, wave_speed, ratio),
            law_compression_speed(ar, mr_, phi0, phi_max, wave_speed, ratio))
    xl = law_energy(al, ml_, phi0, phi_max, modulus, ratio)
    xr = law_energy(ar, mr_, phi0, phi_max, modulus, ratio)
    return _continuous_of(al, bl, ar, br, sl, sr, c, xl, xr, rho_p)


@inline_kernel
def surface_speed(b, phi, inner, c):
    """The speed (``b`` > 0 outward) at which a free-surface cell's grains cross into the
    empty cell in one grain step (c = dt/dx), ``numerics.grain_flux = 'continuous'``.

    A cell of packing phi behind which (``inner``, its other neighbour) the grains are
    denser is filled over phi / inner of its length from that side: its grains must
    first cross the empty part (1 - phi / inner) dx, and pass only what moves beyond
    it.  A surface moved into its cell by U so waits until it is back at the face
    (with Lax-Friedrichs' upwind crossing, the grains of a cell whose surface sinks
    and rises again crossed at once: a cloud seeded above a bed whose surface never
    reached the face).  A cell as dense as the one behind it is full: ``b`` itself.
    """
    if inner > phi:
        return max(0.0, b - (1.0 - phi / inner) / c)
    return b


@kernel
def continuous_fluxes(ph, held, tps, pm, pl, vl, pr, vr, wf, gl0, gl1, gr1, gl2, gl3, lo, hi, n,
                      c, rho_p, solid_cp, phi0, phi_max, modulus, wave_speed, bc_right, support,
                      fric, ratio):
    """``numerics.grain_flux = 'continuous'``: after :func:`.grains.grain_fluxes`, the fluxes
    of faces lo..hi between two occupied cells from :func:`_lf_continuous` (the plastic law,
    ``ratio`` > 0: :func:`_lf_continuous_law`, each state on the branch of its cell's largest
    packing ``pm``), and of a free surface with the crossing speed of :func:`surface_speed`.

    Walls, the grid, the far end and the faces the friction holds keep
    :func:`.grains.grain_fluxes`' (and the face packing the gas sees is the same); a pass of
    its own, so that the default scheme's compiled code stays bit for bit.
    """
    for f in range(lo, hi + 1):
        occ_l = f > 0 and ph[f - 1 + NG] > 0.0
        occ_r = f < n and ph[f + NG] > 0.0
        if not (occ_l or occ_r) or f == 0 or f == n or f == support:
            continue
        if fric > 0.0 and not (occ_l and held[f - 1 + NG] == 0.0) \
                and not (occ_r and held[f + NG] == 0.0):
            continue
        g0, g1, g2 = 0.0, 0.0, 0.0
        if occ_l and occ_r and ratio == 0.0:
            g0, g1, g2 = _lf_continuous(pr[f - 1], vr[f - 1], pl[f], vl[f], rho_p, phi0,
                                        phi_max, modulus, wave_speed)
        elif occ_l and occ_r:
            g0, g1, g2 = _lf_continuous_law(pr[f - 1], vr[f - 1], pl[f], vl[f],
                                            face_top(ph[f - 1 + NG], pm[f - 1 + NG]),
                                            face_top(ph[f + NG], pm[f + NG]), rho_p, phi0,
                                            phi_max, modulus, wave_speed, ratio)
        elif occ_l:
            a, b = pr[f - 1], vr[f - 1]
            cross = surface_speed(b, ph[f - 1 + NG], ph[f - 2 + NG], c) if b > 0.0 else b
            if cross * a * c > PHI_VOID:
                g0, g1, g2 = _upwind(a, b, face_top(ph[f - 1 + NG], pm[f - 1 + NG]), rho_p,
                                     phi0, phi_max, modulus, ratio)
                # the grains that cross carry their own velocity and energy
                g0, g1, g2 = g0 * (cross / b), g1 * (cross / b), g2 * (cross / b)
        else:
            a, b = pl[f], vl[f]
            cross = -surface_speed(-b, ph[f + NG], ph[f + 1 + NG], c) if b < 0.0 else b
            if -cross * a * c > PHI_VOID:
                g0, g1, g2 = _upwind(a, b, face_top(ph[f + NG], pm[f + NG]), rho_p, phi0,
                                     phi_max, modulus, ratio)
                g0, g1, g2 = g0 * (cross / b), g1 * (cross / b), g2 * (cross / b)
        tl = tps[f - 1 + NG] if occ_l else tps[f + NG]
        tr = tps[f + NG] if occ_r else tl
        store_face(gl0, gl1, gr1, gl2, gl3, f, g0, g1, g1, g2, wf[f], tl, tr, rho_p, solid_cp)
