"""The grains' part of the deformable-skeleton loop: stress law, free surfaces, walls, gravity.

The grains live on the whole gas grid: a cell with phi = 0 is gas, and the
loops run over a window of the occupied cells plus one empty cell on each
side (recomputed every grain step; grains advance at most one cell per step).

Faces, for the grains (face f between cells f-1 and f):

- both cells occupied: MUSCL-Hancock face states and a local Lax-Friedrichs
  flux of (phi, rho_p phi v, E_s) with the intergranular stress; the gas sees
  the harmonic mean of the two face packings (:func:`face_packing`);
- one cell occupied, the other empty: a free surface.  Zero traction, and
  the fluxes are upwinded from the occupied side (only what the grains'
  own velocity carries crosses, so a bed at rest does not spread);
- the end-wall (f = 0), a closed far end and the support grid: a wall that
  pushes and does not pull (the traction max(g1, 0) of the mirror state, no
  volume flux).  The grid holds grains on either side; gas passes it.

Gravity (g > 0 toward the end-wall, the grains only) is written as the flux
of the weight W_f = rho_p g dx sum_{j >= f} phi_j of the grains beyond face
f: the momentum flux is P_f = (stress and momentum flux) - W_f, whose
difference is -rho_p phi_i g dx.  A compressed cell reconstructs the
deviation D = sigma - W from the discrete hydrostatic state (constant at
rest) instead of phi, and its face packings are the inverse of the stress
law at W_f + D_f (hydrostatic reconstruction).  At rest D is constant to
round-off, so the face states on both sides of a face agree, the
Lax-Friedrichs dissipation vanishes and the flux differences cancel: a
bed at rest under gravity stays at rest, to round-off of sigma(phi).
The work of gravity is -rho_p g dt (G_i + G_{i+1}) / 2 per cell with G the
volume fluxes at the cell's faces: with the grains' potential energy
rho_p g phi x it is exactly conserved (summation by parts).

Side-wall friction (issue 18) is an implicit Coulomb projection of each
cell's momentum after its update (:func:`grain_update`); a face between
cells the friction held is static (:func:`_static_face`).  The compaction
viscosity is a backward-Euler tridiagonal step (:mod:`.compaction_viscosity`).

A cell whose packing falls below :data:`PHI_VOID` (its grains have all
but left) gives them to its fuller neighbour (mass, momentum and thermal
energy; the kinetic energy the merge loses heats the grains): it is gas
again, with phi = 0 exactly.
"""

import math

from ._jit import inline_kernel, kernel
from .finite_volume import BC_WALL, NG, STATUS_NONPHYSICAL, STATUS_OK
from .reconstruction import limited_slope

STATUS_PACKING = 4   # phi left [0, phi_max): eps left (0, 1] or packed beyond the law's limit

#: a packing below this (and above 0) is merged into the neighbour cell: gas again
PHI_VOID = 1.0e-9


# -- the stress law -----------------------------------------------------------------------

@inline_kernel
def stress(phi, phi0, phi_max, modulus):
    """Intergranular stress sigma(phi) in Pa; ``modulus`` = rho_p c_s^2."""
    x = phi - phi0
    return modulus * x * (phi_max - phi0) / (phi_max - phi) if x > 0.0 else 0.0


@inline_kernel
def stress_inverse(s, phi0, phi_max, modulus):
    """The packing of stress ``s`` (phi0 for s <= 0): the inverse of :func:`stress`."""
    if s <= 0.0:
        return phi0
    span = phi_max - phi0
    return phi0 + s * span / (modulus * span + s)


@inline_kernel
def stress_slope(phi, phi0, phi_max, modulus):
    """d sigma / d phi (0 when loose); rho_p c_s^2 at phi0 on the compressed side."""
    r = (phi_max - phi0) / (phi_max - phi)
    return modulus * r * r if phi > phi0 else 0.0


@inline_kernel
def elastic_energy(phi, phi0, phi_max, modulus):
    """Elastic energy per mixture volume, rho_p phi e_s(phi), in J/m^3.

    e_s = int_phi0^phi sigma / (rho_p phi'^2) dphi' in closed form, written
    with log1p so that the O(x^2) result of O(x) terms keeps its digits.
    """
    x = phi - phi0
    if x <= 0.0:
        return 0.0
    span = phi_max - phi0
    c = span / (phi_max * phi_max)
    f = c * (math.log1p(x / phi0) - math.log1p(-x / span)) - x / (phi_max * phi)
    return modulus * span * f * phi


@inline_kernel
def skeleton_speed(phi, phi0, phi_max, wave_speed):
    """Small-strain wave speed of the dry skeleton sqrt(sigma'/rho_p) at phi."""
    return wave_speed * (phi_max - phi0) / (phi_max - phi) if phi > phi0 else 0.0


@inline_kernel
def signal_speed(phi, phi0, phi_max, wave_speed):
    """Grain signal speed for the time step: the compression wave's.

    A loose packing has no wave of its own, but one step can compress it; a
    speed of 0 there would let the first compression run at the gas's time
    step with a stiff skeleton (unstable).
    """
    return wave_speed * (phi_max - phi0) / (phi_max - max(phi, phi0))


# -- the plastic law (issue 18; ``ratio`` = 0: the elastic law above, bit for bit) ---------
#
# A state is (phi, pm) with pm the largest packing the grains reached (``ratio`` > 0).
# Loading (phi >= pm): sigma_L(phi) = stress(phi); unloading: the line of slope
# M_u = ratio * sigma_L'(pm) from (pm, sigma_L(pm)) down to zero stress at
# phi_z = pm - sigma_L(pm) / M_u (the permanent compaction), 0 looser than phi_z.

@inline_kernel
def cell_max_packing(phi, s3, ratio):
    """phi_m of a cell from its conserved s3 = phi phi_m: max(s3 / phi, phi); 0 if elastic.

    A phi_m within 1e-12 (relative) of phi is phi: the round-off of the product s3 =
    phi phi_m, which would otherwise ratchet phi_m up and put a cell at rest on its
    unloading line (r times steeper), where its round-off is amplified.  An unloading
    slower than 1e-12 of the packing per grain step is therefore reversible.
    """
    if ratio == 0.0 or phi == 0.0:
        return 0.0
    top = s3 / phi
    # s3 / phi of a cell on its loading branch (s3 = phi phi) is phi to round-off
    return phi if top <= phi * (1.0 + 1e-12) else top


@inline_kernel
def face_top(phi, pm):
    """The largest packing a cell's face states take: 0 (the loading curve) for a cell on
    its loading branch, whose profile within the cell was loaded point by point; its own
    phi_m for a cell that has unloaded."""
    return 0.0 if phi >= pm else pm


@inline_kernel
def law_stress(phi, pm, phi0, phi_max, modulus, ratio):
    """sigma(phi; pm) of the skeleton law: :func:`stress` when elastic or loading (phi >= pm)."""
    if ratio == 0.0 or phi >= pm:
        return stress(phi, phi0, phi_max, modulus)
    top = stress(pm, phi0, phi_max, modulus)
    if top <= 0.0:
        return 0.0
    return max(0.0, top - ratio * stress_slope(pm, phi0, phi_max, modulus) * (pm - phi))


@inline_kernel
def law_slope(phi, pm, phi0, phi_max, modulus, ratio):
    """d sigma / d phi at (phi; pm): the loading law's, or M_u while unloading and stressed."""
    if ratio == 0.0 or phi >= pm:
        return stress_slope(phi, phi0, phi_max, modulus)
    if law_stress(phi, pm, phi0, phi_max, modulus, ratio) > 0.0:
        return ratio * stress_slope(pm, phi0, phi_max, modulus)
    return 0.0


@inline_kernel
def law_inverse(s, pm, phi0, phi_max, modulus, ratio):
    """The packing of stress ``s`` on the branch of pm (phi_z, or phi0 if loose, for s <= 0)."""
    if ratio == 0.0:
        return stress_inverse(s, phi0, phi_max, modulus)
    top = stress(pm, phi0, phi_max, modulus)
    if top <= 0.0 or s >= top:
        return stress_inverse(s, phi0, phi_max, modulus)
    return pm - (top - max(s, 0.0)) / (ratio * stress_slope(pm, phi0, phi_max, modulus))


@inline_kernel
def law_energy(phi, pm, phi0, phi_max, modulus, ratio):
    """Elastic (recoverable) energy per mixture volume at (phi; pm), J/m^3.

    Elastic law: :func:`elastic_energy`.  Plastic: the work the unloading
    branch of m = max(pm, phi) gives back down to phi_z, phi int_{phi_z}^{phi}
    sigma_U / phi'^2 dphi' = M_u phi (ln(1 + y) - y / (1 + y)), y = (phi -
    phi_z) / phi_z, by its series for small y (the O(y^2) result keeps its digits).
    """
    if ratio == 0.0:
        return elastic_energy(phi, phi0, phi_max, modulus)
    m = max(pm, phi)
    top = stress(m, phi0, phi_max, modulus)
    if top <= 0.0:
        return 0.0
    mu = ratio * stress_slope(m, phi0, phi_max, modulus)
    phi_z = m - top / mu
    x = phi - phi_z
    if x <= 0.0:
        return 0.0
    y = x / phi_z
    if y < 0.02:
        # sum_{j >= 2} (-1)^j (j - 1) / j y^j, to j = 12 (the rest < 1e-16 of the sum)
        f = 0.0
        for j in range(12, 1, -1):
            f = f * y + (1.0 if j % 2 == 0 else -1.0) * (j - 1.0) / j
        f *= y * y
    else:
        f = math.log1p(y) - x / phi
    return mu * f * phi


@kernel
def _law_energy_law(phi, pm, phi0, phi_max, modulus, ratio):
    """:func:`law_energy` compiled once, not inlined (the whole function, as :func:`_lf_law`)."""
    return law_energy(phi, pm, phi0, phi_max, modulus, ratio)


@inline_kernel
def _law_energy_called(phi, pm, phi0, phi_max, modulus, ratio):
    """:func:`law_energy`, the elastic law inlined and the plastic law's a call of
    :func:`_law_energy_law` (a shorter compile), in :func:`cell_energy` and :func:`merge_void`
    only: used everywhere, the call moved the plastic law's results by ulps."""
    if ratio == 0.0:
        return elastic_energy(phi, phi0, phi_max, modulus)
    return _law_energy_law(phi, pm, phi0, phi_max, modulus, ratio)


@inline_kernel
def cell_energy(memo, k, phi, pm, phi0, phi_max, modulus, ratio):
    """:func:`law_energy` of cell ``k``'s state (phi; pm), remembered: ``memo`` rows 0-2
    holds the phi, pm and energy of the cell's last evaluation (NaN: none).

    The loop needs a cell's energy up to six times a gas step at one state (primitives,
    sources, the grain update); the same arguments give the same bits, so only a state
    not met before is computed.
    """
    if memo[0, k] == phi and memo[1, k] == pm:
        return memo[2, k]
    e = _law_energy_called(phi, pm, phi0, phi_max, modulus, ratio)
    memo[0, k] = phi
    memo[1, k] = pm
    memo[2, k] = e
    return e


@inline_kernel
def law_speed(phi, pm, phi0, phi_max, modulus, wave_speed, ratio):
    """A face state's wave speed: :func:`skeleton_speed`, or sqrt(ratio) times that at
    max(pm, phi) when the plastic skeleton is stressed (its unloading wave; 0 if unstressed)."""
    if ratio == 0.0:
        return skeleton_speed(phi, phi0, phi_max, wave_speed)
    if law_stress(phi, pm, phi0, phi_max, modulus, ratio) > 0.0:
        return math.sqrt(ratio) * skeleton_speed(max(pm, phi), phi0, phi_max, wave_speed)
    return 0.0


@inline_kernel
def law_signal_speed(phi, pm, phi0, phi_max, wave_speed, ratio):
    """:func:`signal_speed`; plastic: sqrt(ratio) times that at max(pm, phi) (the unloading wave)."""
    if ratio == 0.0:
        return signal_speed(phi, phi0, phi_max, wave_speed)
    return math.sqrt(ratio) * signal_speed(max(pm, phi), phi0, phi_max, wave_speed)


@inline_kernel
def law_compression_speed(phi, top, phi0, phi_max, wave_speed, ratio):
    """The speed of a compression from a face state (phi; largest packing ``top``, 0 on the
    loading curve), never 0: :func:`signal_speed` on the loading curve (elastic law, or a
    cell on its loading branch); the reloading line's, sqrt(ratio) times that at ``top``,
    for a state that has unloaded (stressed or not: it reloads along that line).  Unlike
    :func:`law_signal_speed` (the time step's bound, the unloading wave of every plastic
    state), a loading state's compression runs at the loading curve's speed."""
    if ratio == 0.0 or phi >= top:
        return signal_speed(phi, phi0, phi_max, wave_speed)
    return math.sqrt(ratio) * signal_speed(top, phi0, phi_max, wave_speed)


@inline_kernel
def plastic_heat(phi, pm_old, phi0, phi_max, modulus, ratio):
    """H_p of a step that brings a cell's state to phi from the max packing pm_old (J/m^3).

    0 unless it loads beyond pm_old; then the energy the loading branch's work
    would leave, E(pm_old; pm_old) + E_L(phi) - E_L(pm_old), minus what the new
    state (phi; phi) holds.
    """
    if ratio == 0.0 or not phi > pm_old:
        return 0.0
    e_cont = law_energy(pm_old, pm_old, phi0, phi_max, modulus, ratio) \
        + elastic_energy(phi, phi0, phi_max, modulus) - elastic_energy(pm_old, phi0, phi_max,
                                                                      modulus)
    return e_cont - law_energy(phi, phi, phi0, phi_max, modulus, ratio)


# -- the window, primitives and ghosts ------------------------------------------------------

@kernel
def occupied_range(s0, lo, hi):
    """(first, last + 1) of the cells lo..hi-1 with grains; (0, 0) if none."""
    first = -1
    last = -1
    for i in range(lo, hi):
        if s0[i] != 0.0:
            if first < 0:
                first = i
            last = i
    if first < 0:
        return 0, 0
    return first, last + 1


@kernel
def grain_primitives(s0, s1, s2, s3, ph, vs, sg, tps, pm, lo, hi, rho_p, solid_cp, phi0,
                     phi_max, modulus, wave_speed, ratio):
    """Grain primitives of cells lo..hi-1 (phi = 0: no grains). Returns (status, bad, speed).

    ``pm`` gets each cell's largest packing (:func:`cell_max_packing`; 0: elastic law).
    """
    s_solid = 0.0
    for i in range(lo, hi):
        phi = s0[i]
        k = i + NG
        if phi == 0.0:
            ph[k] = 0.0
            vs[k] = 0.0
            sg[k] = 0.0
            tps[k] = 0.0
            pm[k] = 0.0
            continue
        if not (phi > 0.0 and phi < phi_max):
            return STATUS_PACKING, i, s_solid
        m_s = rho_p * phi
        v = s1[i] / m_s
        if not math.isfinite(v):
            return STATUS_NONPHYSICAL, i, s_solid
        top = cell_max_packing(phi, s3[i], ratio)
        ph[k] = phi
        vs[k] = v
        sg[k] = law_stress(phi, top, phi0, phi_max, modulus, ratio)
        tps[k] = s2[i] / (m_s * solid_cp)
        pm[k] = top
        s_solid = max(s_solid, abs(v) + law_signal_speed(phi, top, phi0, phi_max, wave_speed,
                                                         ratio))
    return STATUS_OK, -1, s_solid


@kernel
def grain_ghosts(ph, vs, sg, tps, pm, n, bc_right):
    """Ghost grains: a mirror at the end-wall; at the far end a mirror (wall) or a copy."""
    sign = -1.0 if bc_right == BC_WALL else 1.0
    for g in range(NG):
        inner = NG + g
        ghost = NG - 1 - g
        ph[ghost], vs[ghost], sg[ghost], tps[ghost] = ph[inner], -vs[inner], sg[inner], tps[inner]
        pm[ghost] = pm[inner]
        inner = NG + n - 1 - g if bc_right == BC_WALL else NG + n - 1
        ghost = NG + n + g
        ph[ghost], vs[ghost], sg[ghost], tps[ghost] = ph[inner], sign * vs[inner], sg[inner], \
            tps[inner]
        pm[ghost] = pm[inner]


@kernel
def hydrostatic_weight(s0, wf, lo, hi, wdx):
    """Weight of the grains beyond each face lo..hi, wf[f] = wdx sum_{j >= f} phi_j (Pa).

    ``wdx`` = rho_p g dx; the same sum builds the initial equilibrium.
    """
    wf[hi] = 0.0
    for f in range(hi - 1, lo - 1, -1):
        wf[f] = wf[f + 1] + wdx * s0[f]


@kernel
def grain_slopes(ph, vs, sg, wf, dph, dvs, dev, ddev, lo, hi, n, order, limiter, gravity,
                 support):
    """Limited slopes of phi and v (and of D = sigma - W under gravity) in cells lo..hi-1.

    A cell next to an empty cell or the grid is flat (first order at a free
    surface).  Under gravity ``dev`` gets D of every occupied cell and its
    mirror at the end-wall's ghost.
    """
    if gravity != 0.0:
        for i in range(lo, hi):
            k = i + NG
            dev[k] = sg[k] - 0.5 * (wf[i] + wf[i + 1]) if ph[k] > 0.0 else 0.0
        if lo == 0:
            dev[NG - 1] = dev[NG]
        if hi == n:
            dev[NG + n] = dev[NG + n - 1]
    for i in range(lo, hi):
        k = i + NG
        flat = order == 1 or ph[k] == 0.0 or ph[k - 1] == 0.0 or ph[k + 1] == 0.0 \
            or i == support or i + 1 == support
        if flat:
            dph[k] = 0.0
            dvs[k] = 0.0
            ddev[k] = 0.0
        else:
            dph[k] = limited_slope(limiter, ph[k] - ph[k - 1], ph[k + 1] - ph[k])
            dvs[k] = limited_slope(limiter, vs[k] - vs[k - 1], vs[k + 1] - vs[k])
            ddev[k] = limited_slope(limiter, dev[k] - dev[k - 1], dev[k + 1] - dev[k]) \
                if gravity != 0.0 else 0.0


@kernel
def merge_void(q2, s0, s1, s2, s3, ph, vs, sg, tps, pm, lo, hi, n, rho_p, phi0, phi_max,
               modulus, support, ratio):
    """Give the grains of a nearly empty cell (phi < PHI_VOID) to its fuller neighbour.

    Mass, momentum, thermal energy and s3 = phi phi_m (the plastic law's) move;
    the mixture energy keeps the grains' mechanical energy of both cells
    before and after, the part the merge loses (two velocities made one, a
    packing's stored energy) heats the grains.  Returns merges.
    """
    merges = 0
    for i in range(lo, hi):
        phi = s0[i]
        if phi == 0.0 or phi >= PHI_VOID:
            continue
        # the fuller neighbour (not across the grid); a dust cell with a fuller neighbour,
        # even a dusty one, always merges, so that dust does not drift off as a cloud
        j = -1
        best = abs(phi)
        if i > 0 and i != support and s0[i - 1] > best:
            j, best = i - 1, s0[i - 1]
        if i + 1 < n and i + 1 != support and s0[i + 1] > best:
            j = i + 1
        if j < 0 or not s0[j] + phi > 0.0:
            continue
        pm_i = cell_max_packing(phi, s3[i], ratio) if phi > 0.0 else 0.0
        e_i = (0.5 * s1[i] * s1[i] / (rho_p * phi) if phi > 0.0 else 0.0) \
            + _law_energy_called(phi, pm_i, phi0, phi_max, modulus, ratio)
        e_old = 0.5 * s1[j] * s1[j] / (rho_p * s0[j]) + _law_energy_called(
            s0[j], cell_max_packing(s0[j], s3[j], ratio), phi0, phi_max, modulus, ratio)
        s0[j] += phi
        s1[j] += s1[i]
        pm_j = 0.0
        if ratio != 0.0:
            s3[j] += s3[i]
            pm_j = cell_max_packing(s0[j], s3[j], ratio)
            s3[j] = s0[j] * pm_j
            s3[i] = 0.0
        e_new = 0.5 * s1[j] * s1[j] / (rho_p * s0[j]) + _law_energy_called(
            s0[j], pm_j, phi0, phi_max, modulus, ratio)
        q2[i] -= e_i
        q2[j] += e_new - e_old
        s2[j] += s2[i] + (e_old + e_i - e_new)
        s0[i] = 0.0
        s1[i] = 0.0
        s2[i] = 0.0
        k = i + NG
        ph[k], vs[k], sg[k], tps[k], pm[k] = 0.0, 0.0, 0.0, 0.0, 0.0
        merges += 1
    return merges


# -- one grain step -------------------------------------------------------------------------

@inline_kernel
def _lf_fluxes(al, bl, ar, br, sl, sr, s, el, er, rho_p):
    """Lax-Friedrichs fluxes of a face from its states' stresses, wave speed and energies."""
    ml = rho_p * al * bl
    mr = rho_p * ar * br
    g0 = 0.5 * (al * bl + ar * br) - 0.5 * s * (ar - al)
    g1 = 0.5 * (ml * bl + sl + mr * br + sr) - 0.5 * s * (mr - ml)
    g2 = 0.5 * (bl * (el + sl) + br * (er + sr)) - 0.5 * s * (er - el)
    return g0, g1, g2


@inline_kernel
def _lf_elastic(al, bl, ar, br, rho_p, phi0, phi_max, modulus, wave_speed):
    """:func:`_lf` of the elastic law, which calls its own functions in a branch of their
    own: the compiler then contracts the float operations as it did before the plastic
    law (a shared call through the law_* functions moved results by ulps)."""
    # the face's own wave speeds (0 when loose, so that grains at rest stay so)
    sl = stress(al, phi0, phi_max, modulus)
    sr = stress(ar, phi0, phi_max, modulus)
    s = max(abs(bl) + skeleton_speed(al, phi0, phi_max, wave_speed),
            abs(br) + skeleton_speed(ar, phi0, phi_max, wave_speed))
    el = rho_p * al * 0.5 * bl * bl + elastic_energy(al, phi0, phi_max, modulus)
    er = rho_p * ar * 0.5 * br * br + elastic_energy(ar, phi0, phi_max, modulus)
    return _lf_fluxes(al, bl, ar, br, sl, sr, s, el, er, rho_p)


@kernel
def _lf_law(al, bl, ar, br, ml_, mr_, rho_p, phi0, phi_max, modulus, wave_speed, ratio):
    """:func:`_lf` compiled once, not inlined: the plastic law's fluxes.

    The whole function, elastic branch first: the plastic branch's law_* calls then
    know ``ratio`` != 0 and compile to what inlining gave (a copy of the plastic
    branch alone moved the plastic law's results by ulps).
    """
    if ratio == 0.0:
        return _lf_elastic(al, bl, ar, br, rho_p, phi0, phi_max, modulus, wave_speed)
    sl = law_stress(al, ml_, phi0, phi_max, modulus, ratio)
    sr = law_stress(ar, mr_, phi0, phi_max, modulus, ratio)
    s = max(abs(bl) + law_speed(al, ml_, phi0, phi_max, modulus, wave_speed, ratio),
            abs(br) + law_speed(ar, mr_, phi0, phi_max, modulus, wave_speed, ratio))
    el = rho_p * al * 0.5 * bl * bl + law_energy(al, ml_, phi0, phi_max, modulus, ratio)
    er = rho_p * ar * 0.5 * br * br + law_energy(ar, mr_, phi0, phi_max, modulus, ratio)
    return _lf_fluxes(al, bl, ar, br, sl, sr, s, el, er, rho_p)


@inline_kernel
def _lf(al, bl, ar, br, ml_, mr_, rho_p, phi0, phi_max, modulus, wave_speed, ratio):
    """Local Lax-Friedrichs fluxes (volume, momentum + stress, mechanical energy) of a face.

    ``ml_``, ``mr_``: the largest packings of the cells the two states come from.
    The elastic law's branch is inlined at every call (its bits depend on it: with the
    whole function called, the elastic results moved by ulps); the plastic law's is
    the call of :func:`_lf_law`, so that its law_* functions are not inlined four
    times into :func:`grain_fluxes` (its cold compile about 4x shorter; docs/performance.md).
    """
    if ratio == 0.0:
        return _lf_elastic(al, bl, ar, br, rho_p, phi0, phi_max, modulus, wave_speed)
    return _lf_law(al, bl, ar, br, ml_, mr_, rho_p, phi0, phi_max, modulus, wave_speed, ratio)


@inline_kernel
def face_packing(a, b):
    """The packing the gas sees at a face between two grain-carrying states a and b.

    Their harmonic mean 2 a b / (a + b): the arithmetic mean to second order in the
    jump b - a (exactly a when b == a), and never more than twice the looser side.
    Each cell's grains feel the gas pressure at a face as phi_f (p_f - p_i), and the
    gas sees eps_f = 1 - phi_f.  With the arithmetic mean, a cell holding only a trace
    of grains next to a dense one (grains that just crossed a free surface: phi_i =
    1e-8 beside 0.58) got a force phi_f / phi_i ~ 3e7 times its own share: its grains
    reached thousands of m/s within one grain step, and the next step's
    Lax-Friedrichs flux (at that speed) threw the dense cell's grains across the
    surface.  Bounded so, the force per grain volume stays of the order of the
    pressure gradient's.
    """
    if a == b:
        return a
    return 2.0 * a * b / (a + b)


@inline_kernel
def _upwind_elastic(a, b, rho_p, phi0, phi_max, modulus):
    """:func:`_upwind` of the elastic law (in a branch of its own, as in :func:`_lf`)."""
    return a * b, rho_p * a * b * b, b * (rho_p * a * 0.5 * b * b
                                          + elastic_energy(a, phi0, phi_max, modulus))


@kernel
def _upwind_law(a, b, top, rho_p, phi0, phi_max, modulus, ratio):
    """:func:`_upwind` compiled once, not inlined: the plastic law's (the whole function, as
    :func:`_lf_law`)."""
    if ratio == 0.0:
        return _upwind_elastic(a, b, rho_p, phi0, phi_max, modulus)
    return a * b, rho_p * a * b * b, b * (rho_p * a * 0.5 * b * b
                                          + law_energy(a, top, phi0, phi_max, modulus, ratio))


@inline_kernel
def _upwind(a, b, top, rho_p, phi0, phi_max, modulus, ratio):
    """Free-surface fluxes of the occupied side's state (a, b; max packing ``top``) when it
    moves out: no traction.  The elastic law inlined, the plastic law's a call of
    :func:`_upwind_law` (as :func:`_lf`)."""
    if ratio == 0.0:
        return _upwind_elastic(a, b, rho_p, phi0, phi_max, modulus)
    return _upwind_law(a, b, top, rho_p, phi0, phi_max, modulus, ratio)


@kernel
def grain_face_states(ph, vs, sg, pm, wf, dph, dvs, dev, ddev, dpg, pl, vl, pr, vr, lo, hi,
                      half, rho_p, phi0, phi_max, modulus, gravity, dx, ratio):
    """Hancock face states (phi, v) at the lower (pl, vl) and upper (pr, vr) face of each cell.

    A stressed cell under gravity takes its face packings from the
    hydrostatic reconstruction of D = sigma - W (see the module notes), on
    its own branch of the law (its largest packing ``pm``).
    """
    for i in range(lo, hi):
        k = i + NG
        phi, v, dphi, dv = ph[k], vs[k], dph[k], dvs[k]
        if phi == 0.0:
            pl[i], pr[i], vl[i], vr[i] = 0.0, 0.0, 0.0, 0.0
            continue
        if gravity != 0.0 and sg[k] > 0.0:
            dd = ddev[k]
            top = face_top(phi, pm[k])
            a0 = law_inverse(wf[i] + (dev[k] - 0.5 * dd), top, phi0, phi_max, modulus, ratio)
            b0 = law_inverse(wf[i + 1] + (dev[k] + 0.5 * dd), top, phi0, phi_max, modulus,
                             ratio)
            dphi = b0 - a0
            cphi = half * (v * dphi + phi * dv)
            cv = half * (v * dv + dd / (rho_p * phi) + dpg[i] / rho_p)
            a = a0 - cphi
            b = b0 - cphi
        else:
            cphi = half * (v * dphi + phi * dv)
            cv = half * (v * dv + law_slope(phi, pm[k], phi0, phi_max, modulus, ratio) * dphi
                         / (rho_p * phi) + dpg[i] / rho_p) + half * gravity * dx
            a = phi - 0.5 * dphi - cphi
            b = phi + 0.5 * dphi - cphi
        if a > 0.0 and b > 0.0 and a < phi_max and b < phi_max:
            pl[i], pr[i] = a, b
            vl[i], vr[i] = v - 0.5 * dv - cv, v + 0.5 * dv - cv
        else:
            pl[i], pr[i] = phi, phi
            vl[i], vr[i] = v - cv, v - cv


@inline_kernel
def _deviation(ph, sg, wf, i):
    """D_i = sigma_i - (W_i + W_{i+1}) / 2 of an occupied cell (sigma without gravity)."""
    return sg[i + NG] - 0.5 * (wf[i] + wf[i + 1])


@kernel
def _static_face(ph, sg, wf, gl0, gl1, gr1, gl2, gl3, phf, f, n, occ_l, occ_r, bc_right,
                 support, gravity):
    """Fluxes of a face whose grains the wall friction holds (at rest).

    Nothing moves across it (no volume, energy or heat flux; the Hancock
    predictor's O(dt) face velocities are left out), and it carries the
    static stress W_f + D of a cell (between two cells the one farther from
    the support, the far side for gravity >= 0; a wall or a closed end
    pushes with W_f + D of its cell and does not pull; a free surface carries
    none).  So a bed at rest whose cells the friction holds
    (:func:`grain_update`) keeps every bit of its state: the discrete
    equilibria are the profiles with |D_{i+1} - D_i| <= dx fric sigma_i
    (gravity >= 0; :func:`shockbed.models.deformable.janssen_packing`).
    """
    w = wf[f]
    g1, h1 = 0.0, 0.0
    wall = f == 0 or f == support or (f == n and bc_right == BC_WALL)
    if occ_l and occ_r and not wall:
        # the D of the cell farther from what holds the bed: one-sided, so that the net
        # force on a cell is -(D_{i+1} - D_i), compact (a mean of the two cells' D would
        # leave every other cell's D free: a held checkerboard)
        g1 = w + _deviation(ph, sg, wf, f if gravity >= 0.0 else f - 1)
        h1 = g1
        face = 0.5 * (ph[f - 1 + NG] + ph[f + NG])
    else:
        face = 0.0
        if occ_l:
            if wall or f == n:
                g1 = w + _deviation(ph, sg, wf, f - 1)
                g1 = max(g1, 0.0) if wall else g1
            h1 = g1
            face = ph[f - 1 + NG]
        if occ_r:
            h1 = max(w + _deviation(ph, sg, wf, f), 0.0) if wall else 0.0
            if not wall:
                g1 = h1
            face = ph[f + NG] if not occ_l else 0.5 * (face + ph[f + NG])
    gl0[f] = 0.0
    gl1[f] = g1 - w
    gr1[f] = h1 - w
    gl2[f] = 0.0
    gl3[f] = 0.0
    phf[f] = face


@inline_kernel
def store_face(gl0, gl1, gr1, gl2, gl3, f, g0, g1, h1, g2, w, tl, tr, rho_p, solid_cp):
    """Store face f's fluxes: volume g0, momentum g1 (h1) minus the weight w as the left
    (right) cell sees it, mechanical energy g2, and the thermal energy the volume flux
    carries from its upwind cell (temperatures tl, tr)."""
    gl0[f] = g0
    gl1[f] = g1 - w
    gr1[f] = h1 - w
    gl2[f] = g2
    gl3[f] = rho_p * solid_cp * g0 * (tl if g0 > 0.0 else tr)


@kernel
def grain_fluxes(ph, held, sg, tps, pm, pl, vl, pr, vr, wf, gl0, gl1, gr1, gl2, gl3, phf, lo, hi,
                 n, c, rho_p, solid_cp, phi0, phi_max, modulus, wave_speed, bc_right, support,
                 fric, gravity, ratio):
    """Fluxes of faces lo..hi: volume, momentum minus the weight (seen by the left cell in
    ``gl1``, by the right one in ``gr1``: they differ at the grid), mechanical and thermal
    energy, and the face packing the gas sees.

    A free surface passes grains only if the step (c = dt/dx) would bring more than
    PHI_VOID into the empty cell: round-off motion of a surface at rest seeds no dust.
    With wall friction (``fric`` > 0) a face whose grains the friction all held in
    the last grain step (``held``, per cell as ``ph``) is static (:func:`_static_face`).
    A face state carries the largest packing ``pm`` of the cell it comes from.
    """
    for f in range(lo, hi + 1):
        occ_l = f > 0 and ph[f - 1 + NG] > 0.0
        occ_r = f < n and ph[f + NG] > 0.0
        if fric > 0.0 and (occ_l or occ_r) and not (occ_l and held[f - 1 + NG] == 0.0) \
                and not (occ_r and held[f + NG] == 0.0):
            _static_face(ph, sg, wf, gl0, gl1, gr1, gl2, gl3, phf, f, n, occ_l, occ_r,
                         bc_right, support, gravity)
            continue
        g0, g1, h1, g2 = 0.0, 0.0, 0.0, 0.0
        face = 0.0
        tl, tr = 0.0, 0.0
        if f == 0 or f == support or (f == n and bc_right == BC_WALL):
            # a wall: the mirror state's traction, pushing only; no volume flux
            if occ_l:
                a, b, top = pr[f - 1], vr[f - 1], face_top(ph[f - 1 + NG], pm[f - 1 + NG])
                _, t, _ = _lf(a, b, a, -b, top, top, rho_p, phi0, phi_max, modulus, wave_speed,
                              ratio)
                g1 = max(t, 0.0)
                face = a
            if occ_r:
                a, b, top = pl[f], vl[f], face_top(ph[f + NG], pm[f + NG])
                _, t, _ = _lf(a, -b, a, b, top, top, rho_p, phi0, phi_max, modulus, wave_speed,
                              ratio)
                h1 = max(t, 0.0)
                face = a if not occ_l else face_packing(face, a)
        elif f == n:
            # transmissive far end: the grains leave with their own flux
            if occ_l:
                a, b, top = pr[f - 1], vr[f - 1], face_top(ph[f - 1 + NG], pm[f - 1 + NG])
                g0, g1, g2 = _lf(a, b, a, b, top, top, rho_p, phi0, phi_max, modulus, wave_speed,
                                 ratio)
                h1 = g1
                face = a
                tl = tps[f - 1 + NG]
                tr = tl
        elif occ_l and occ_r:
            al, bl, ar, br = pr[f - 1], vr[f - 1], pl[f], vl[f]
            g0, g1, g2 = _lf(al, bl, ar, br, face_top(ph[f - 1 + NG], pm[f - 1 + NG]),
                             face_top(ph[f + NG], pm[f + NG]), rho_p, phi0, phi_max,
                             modulus, wave_speed, ratio)
            h1 = g1
            face = face_packing(al, ar)
            tl, tr = tps[f - 1 + NG], tps[f + NG]
        elif occ_l:
            a, b = pr[f - 1], vr[f - 1]
            if b * a * c > PHI_VOID:
                g0, g1, g2 = _upwind(a, b, face_top(ph[f - 1 + NG], pm[f - 1 + NG]), rho_p, phi0,
                                     phi_max, modulus, ratio)
            h1 = g1
            face = a
            tl = tps[f - 1 + NG]
            tr = tl
        elif occ_r:
            a, b = pl[f], vl[f]
            if -b * a * c > PHI_VOID:
                g0, g1, g2 = _upwind(a, b, face_top(ph[f + NG], pm[f + NG]), rho_p, phi0,
                                     phi_max, modulus, ratio)
            h1 = g1
            face = a
            tr = tps[f + NG]
            tl = tr
        store_face(gl0, gl1, gr1, gl2, gl3, f, g0, g1, h1, g2, wf[f], tl, tr, rho_p, solid_cp)
        phf[f] = face


@kernel
def grain_update(q2, s0, s1, s2, s3, ph, vs, sg, pm, held, gl0, gl1, gr1, gl2, gl3, phf, pf, pc,
                 gcls, gfl, gfr, lo, hi, c, dx, rho_p, phi0, phi_max, modulus, gravity, fric,
                 ratio, diag, memo):
    """Advance the grains of cells lo..hi-1 by one grain step (c = dt/dx) from the face fluxes.

    The gas-pressure force follows the face's class at the gas step's start
    (``gcls``: 1 porous face, -phi p_x with the face pressures shared by both
    cells; 2 porosity jump, the forces ``gfl``/``gfr`` on the left/right
    cell's grains; 0 none).  The grains' mechanical energy: what the stress
    flux, the gas-pressure work and gravity should have given a cell minus
    what its new (phi, v) hold moves from E to the grains' thermal energy.

    Side-wall friction (``fric`` = mu_w K P/A, 1/m): an implicit projection of
    the momentum the other forces give, rho_p phi v*, onto the Coulomb bound
    J = dt fric sigma (sigma at the step's start): |rho_p phi v*| <= J sticks
    (v = 0 exactly; ``held`` marks the cell, so that its faces are static in the
    next step: the drag's impulse on a held bed in between is projected with
    the rest), else |rho_p phi v| = |rho_p phi v*| - J.  The kinetic energy
    it removes heats the grains with the compaction heat; the friction heat
    is the friction impulse times the step's mean velocity.  ``diag``
    accumulates the friction impulse per area (slot 0, N s/m2), the friction
    heat per area (1, J/m2), and keeps the most negative compaction heat H_c
    of a cell and step (2, J/m3), the count of cells and steps with H_c below
    -1e-12 of the energies it balances (3), the most negative such
    relative H_c (4), and the sums per area of H_c (5) and of its negative
    values (6), J/m2; slot 8 the plastic heat H_p per area (J/m2), 9 its most
    negative value in a cell and step (J/m3; starts at 0).  ``memo``: the cells'
    elastic energies (:func:`cell_energy`).

    Plastic law (``ratio`` > 0): s3 = phi phi_m moves with the volume flux at
    the upwind cell's phi_m; then phi_m = :func:`cell_max_packing` and s3 = phi phi_m.
    The new state's elastic energy is the recoverable one, so the loop's area
    joins the heat; H_p (:func:`plastic_heat`, >= 0) is its part, H_c = heat -
    friction heat - H_p the scheme's.
    """
    work = -c * dx * rho_p * gravity * 0.5
    for i in range(lo, hi):
        k = i + NG
        if ph[k] == 0.0 and gl0[i] == 0.0 and gl0[i + 1] == 0.0:
            continue
        old = rho_p * ph[k] * 0.5 * vs[k] * vs[k] + cell_energy(memo, k, ph[k], pm[k], phi0,
                                                                 phi_max, modulus, ratio)
        lower = 0.0
        if gcls[i] == 1:
            lower = phf[i] * (pf[i] - pc[i])
        elif gcls[i] == 2:
            lower = gfr[i]
        upper = 0.0
        if gcls[i + 1] == 1:
            upper = -phf[i + 1] * (pf[i + 1] - pc[i])
        elif gcls[i + 1] == 2:
            upper = gfl[i + 1]
        push = c * (lower + upper)
        s0[i] -= c * (gl0[i + 1] - gl0[i])
        s1[i] -= c * (gl1[i + 1] - gr1[i]) - push
        s2[i] -= c * (gl3[i + 1] - gl3[i])
        if ratio != 0.0:
            g, h = gl0[i], gl0[i + 1]
            s3[i] -= c * (h * (pm[k] if h > 0.0 else pm[k + 1])
                          - g * (pm[k - 1] if g > 0.0 else pm[k]))
        lift = work * (gl0[i] + gl0[i + 1])
        q2[i] += lift
        phi = s0[i]
        held[k] = 0.0
        if not phi > 0.0:
            continue
        top = 0.0
        h_p = 0.0
        if ratio != 0.0:
            before = s3[i] / phi
            top = cell_max_packing(phi, s3[i], ratio)
            s3[i] = phi * top
            h_p = plastic_heat(phi, before, phi0, phi_max, modulus, ratio)
            diag[8] += h_p * dx
            diag[9] = min(diag[9], h_p)
        rubbed = 0.0
        free = 0.0
        if fric > 0.0 and sg[k] > 0.0:
            free = s1[i]
            bound = c * dx * fric * sg[k]
            s1[i] = 0.0 if abs(free) <= bound else free - math.copysign(bound, free)
            held[k] = 1.0 if s1[i] == 0.0 else 0.0
            diag[0] += (s1[i] - free) * dx
        v = s1[i] / (rho_p * phi)
        if fric > 0.0 and sg[k] > 0.0:
            # the friction's work with the step's mean velocity, as the gas force's below
            rubbed = (free - s1[i]) * 0.5 * (vs[k] + v)
            diag[1] += rubbed * dx
        new = rho_p * phi * 0.5 * v * v + cell_energy(memo, k, phi, top, phi0, phi_max, modulus,
                                                      ratio)
        heat = -c * (gl2[i + 1] - gl2[i]) + 0.5 * (vs[k] + v) * push + lift - (new - old)
        q2[i] -= heat
        s2[i] += heat
        h_c = heat - rubbed - h_p
        diag[5] += h_c * dx
        if h_c < diag[2]:
            diag[2] = h_c
        if h_c < 0.0:
            diag[6] += h_c * dx
            # (no product of the heat's sum used again: FMA contraction keeps its bits)
            scale = abs(old) + abs(new) + c * (abs(gl2[i + 1]) + abs(gl2[i])) \
                + abs(vs[k] + v) * abs(push) + abs(lift) + rubbed
            rel = h_c / scale
            if rel < -1e-12:
                diag[3] += 1.0
            if rel < diag[4]:
                diag[4] = rel


@kernel
def accumulate(gl0, gl1, gr1, gl2, phf, pf, wf, gcls, phf_sum, ef_sum, lo, hi, n, support,
               weight, sums):
    """Add one grain step's face porosity and energy flux (with the gas-pressure work p_f phi v)
    to the gas step's sums.

    ``sums`` gets the grains' traction on the end-wall and at the far end,
    the grid's net push (flux into its right cell minus out of its left) and
    the gravity force -W at the window's lowest face (all grains lie beyond it).
    """
    for f in range(lo, hi + 1):
        phf_sum[f] += weight * phf[f]
        # the gas pressure of a face is known where the face had grains at the gas step's start
        ef_sum[f] += weight * (gl2[f] + (pf[f] * gl0[f] if gcls[f] != 0 else 0.0))
    if lo == 0:
        sums[0] += weight * (gr1[0] + wf[0])
    if hi == n:
        sums[1] += weight * (gl1[n] + wf[n])
    if 0 < support < n and lo <= support <= hi:
        sums[2] += weight * (gr1[support] - gl1[support])
    sums[3] -= weight * wf[lo]
