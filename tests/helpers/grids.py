"""Uniform grids of the verification tests."""

import numpy as np


def centres(n, length):
    """Cell size and cell-centre coordinates of a uniform grid on [0, length]."""
    dx = length / n
    return dx, (np.arange(n) + 0.5) * dx
