"""Synthetic runs in the shared Dataset schema, and what a drawn figure shows.

The traces are shapes, not physics (see ``test_figures.py``); the figure tests of both
model levels build their runs from them and read the drawn lines back.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure
from matplotlib.text import Text

P1, P2, P5 = 1.0e5, 1.805e5, 3.108e5
F_MM2 = {"N1": 0.00954, "N2": 0.00496, "N3": 0.00099, "N4": 0.00018, "N5": 0.00027}
X_PROBE = {"G": 0.160, "T1": 0.098, "T2": 0.058, "T3": 0.018, "T4": 0.0}
DEPTHS = (22.0, 37.0, 84.0, 138.0)


def make_run(material: str, depth_mm: float, n_t: int = 241) -> xr.Dataset:
    """A run in the shared schema with simple smooth-step traces."""
    L = depth_mm / 1e3
    t = np.linspace(-0.6e-3, 5.0e-3, n_t)
    probes = [p for p, x in X_PROBE.items() if p in ("G", "T4") or x < L]
    tau = 2e-4 + 2e-3 * (1 - F_MM2[material] / 0.01)
    rows = []
    for p in probes:
        x = X_PROBE[p]
        if p == "G":
            t_inc, t_ref = -(x - L) / 446.0, (x - L) / 325.0
            sig = np.where(t > t_inc, P2, P1) + np.where(
                t > t_ref, (P5 - P2) * (0.6 + 0.4 * (1 - np.exp(-(t - t_ref) / tau))), 0.0)
        else:
            t_a = (L - x) / 300.0
            sig = P1 + (P5 - P1) * np.clip(1 - np.exp(-(t - t_a) / tau), 0, None)
        rows.append(sig)
    ds = xr.Dataset(
        data_vars=dict(
            pressure=(("probe", "time"), np.array(rows)),
            temperature=(("probe", "time"), np.full((len(probes), n_t), 293.0)),
            velocity=(("probe", "time"), np.zeros((len(probes), n_t))),
        ),
        coords=dict(time=t, probe=probes, x_probe=("probe", [X_PROBE[p] for p in probes])),
        attrs=dict(material=material, depth_mm=float(depth_mm), eps=0.4, d_mm=1.0,
                   f_mm2=F_MM2[material], ms=1.3, p1=P1, T1=293.0, p2=P2, p5=P5),
    )
    return ds


def add_field(ds: xr.Dataset, n_t: int = 61, n_x: int = 41) -> xr.Dataset:
    """The run with a pressure field: arrival (L - x) / 200 m/s inside the layer."""
    L = ds.attrs["depth_mm"] / 1e3
    tf = np.linspace(0.0, 4e-3, n_t)
    x = np.linspace(0.0, 0.2, n_x)
    t_a = np.where(x <= L, (L - x) / 200.0, -(x - L) / 446.0)
    pf = P1 + (P5 - P1) * np.clip(1 - np.exp(-(tf[:, None] - t_a[None, :]) / 5e-4), 0, None)
    return ds.assign(pressure_field=(("time_field", "x"), pf)).assign_coords(
        time_field=tf, x=x)


def line(fig: Figure, gid: str):
    """The one line of the figure with this gid."""
    found = [ln for ax in fig.axes for ln in ax.get_lines() if ln.get_gid() == gid]
    assert len(found) == 1, f"expected one line {gid!r}, found {len(found)}"
    return found[0]


def legend_texts(fig: Figure) -> list[str]:
    """The texts of every legend of the figure."""
    return [t.get_text() for ax in fig.axes if ax.get_legend() is not None
            for t in ax.get_legend().get_texts()]


def overpressure(ds, probe):
    """A probe's overpressure (bar), as the figures draw it."""
    return (ds.pressure.sel(probe=probe).values - ds.attrs["p1"]) / 1e5


def overlapping_texts(fig):
    """Pairs of visible, non-empty texts of a drawn figure whose boxes intersect."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    # tick labels outside the view interval exist but are not drawn
    hidden = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            tol = 1e-9 * max(abs(lo), abs(hi), 1.0)
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                if not lo - tol <= tick.get_loc() <= hi + tol:
                    hidden.update((id(tick.label1), id(tick.label2)))
    boxes = [(t.get_text(), t.get_window_extent(renderer)) for t in fig.findobj(Text)
             if t.get_visible() and t.get_text().strip() and id(t) not in hidden]
    return [(a, b) for i, (a, ba) in enumerate(boxes) for b, bb in boxes[i + 1:]
            if ba.overlaps(bb) and ba.width > 0 and bb.width > 0]
