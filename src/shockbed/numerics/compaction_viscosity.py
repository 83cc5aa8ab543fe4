"""The compaction viscosity of the deformable-skeleton loop (issue 18): one implicit step.

Apart from :mod:`.grains` (whose grain step it follows once per gas step), so that
each module stays short.
"""

from ._jit import kernel
from .finite_volume import BC_WALL, NG

__all__ = ["viscous_step"]


@kernel
def viscous_step(q2, s0, s1, s2, held, lo, hi, n, c, dx, rho_p, mu_c, support, bc_right,
                 scratch, diag, sums, weight):
    """The bulk-viscous stress tau = (mu_c phi / eps) v_x on the grains, backward Euler.

    Baer & Nunziato's compaction relaxation with incompressible grains.  One
    tridiagonal solve (Thomas) on the grains' velocities of cells lo..hi-1:
    rho_p phi_i (v_i - v*_i) = c (tau_{i+1} - tau_i), tau_f = k_f (v_f - v_{f-1}),
    k_f = mu_c phi_f / (eps_f dx) with phi_f the mean of the face's cells;
    no stress at a free surface, the support grid or a transmissive end; at
    the end-wall and a closed far end the grains' velocity is 0 half a cell
    beyond the cell (k doubled), and the wall's push goes to ``sums`` (as
    :func:`accumulate`).  The kinetic energy it removes heats the grains
    cell by cell: heat_i = c (tau_{i+1} vbar_{i+1} - tau_i vbar_i) - dKE_i =
    rho_p phi_i (v_i - v*_i)^2 / 2 + c (tau_{i+1} (v_{i+1} - v_i) + tau_i (v_i -
    v_{i-1})) / 2 >= 0 (vbar the faces' mean velocity, 0 at a wall), and the
    mixture energy keeps the faces' work c tau vbar: total energy exact.
    ``scratch`` (5, n + 1); ``diag`` slot 7 accumulates the viscous heat per area.
    """
    kf, sub, dia, sup, rhs = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    for f in range(lo, hi + 1):
        occ_l = f > 0 and s0[f - 1] > 0.0
        occ_r = f < n and s0[f] > 0.0
        k = 0.0
        if f == 0 and occ_r:
            k = 2.0 * mu_c * s0[0] / ((1.0 - s0[0]) * dx)
        elif f == n and occ_l and bc_right == BC_WALL:
            k = 2.0 * mu_c * s0[n - 1] / ((1.0 - s0[n - 1]) * dx)
        elif 0 < f < n and f != support and occ_l and occ_r:
            phi_f = 0.5 * (s0[f - 1] + s0[f])
            k = mu_c * phi_f / ((1.0 - phi_f) * dx)
        kf[f] = k
    # the system: sub v_{i-1} + dia v_i + sup v_{i+1} = rhs (a wall's velocity is 0)
    for i in range(lo, hi):
        if s0[i] > 0.0:
            m = rho_p * s0[i]
            sub[i] = -c * kf[i] if i > 0 else 0.0
            sup[i] = -c * kf[i + 1] if i < n - 1 else 0.0
            dia[i] = m + c * (kf[i] + kf[i + 1])
            rhs[i] = s1[i]
        else:
            sub[i], dia[i], sup[i], rhs[i] = 0.0, 1.0, 0.0, 0.0
    for i in range(lo + 1, hi):
        w = sub[i] / dia[i - 1]
        dia[i] -= w * sup[i - 1]
        rhs[i] -= w * rhs[i - 1]
    rhs[hi - 1] /= dia[hi - 1]
    for i in range(hi - 2, lo - 1, -1):
        rhs[i] = (rhs[i] - sup[i] * rhs[i + 1]) / dia[i]
    # rhs holds v; the faces' stress and work, then the cells' energy
    for f in range(lo, hi + 1):
        vl = rhs[f - 1] if f > lo and f - 1 < n and s0[f - 1] > 0.0 else 0.0
        vr = rhs[f] if f < hi and s0[f] > 0.0 else 0.0
        tau = kf[f] * (vr - vl)
        sub[f] = tau
        sup[f] = 0.0 if (f == 0 or f == n) else c * tau * 0.5 * (vl + vr)
    if lo == 0:
        sums[0] -= weight * sub[0]
    if hi == n:
        sums[1] -= weight * sub[n]
    heat_sum = 0.0
    for i in range(lo, hi):
        if not s0[i] > 0.0:
            continue
        m = rho_p * s0[i]
        v_old = s1[i] / m
        v = rhs[i]
        d_ke = 0.5 * m * (v * v - v_old * v_old)
        heat = sup[i + 1] - sup[i] - d_ke
        s1[i] = m * v
        q2[i] += d_ke
        s2[i] += heat
        heat_sum += heat
        if v != 0.0:
            held[i + NG] = 0.0
    diag[7] += heat_sum * dx
