"""The reference ODE integrator of the verification tests (analytic profiles with no closed form)."""

import numpy as np


def rk4_march(rhs, y0, points, h_max):
    """y(x) of y' = rhs(y), y(0) = y0, at ``points``, by classical RK4.

    The points are visited in order of distance from 0 on each side (so the march
    never turns back), in steps of at most ``h_max`` between consecutive points; the
    error is ~ (h_max / L)^4 for a profile of scale L.
    """
    points = np.asarray(points, dtype=float)
    out = np.empty(points.size)
    for side in (1.0, -1.0):
        sel = np.nonzero(points * side >= 0)[0]
        sel = sel[np.argsort(np.abs(points[sel]))]
        x, y = 0.0, y0
        for j in sel:
            steps = max(1, int(np.ceil(abs(points[j] - x) / h_max)))
            h = (points[j] - x) / steps
            for _ in range(steps):
                k1 = rhs(y)
                k2 = rhs(y + 0.5 * h * k1)
                k3 = rhs(y + 0.5 * h * k2)
                k4 = rhs(y + h * k3)
                y += h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
            x = points[j]
            out[j] = y
    return out
