"""One's own experiment: measured traces drawn over the computed ones, one panel per probe."""

from __future__ import annotations

import numpy as np

from ..constants import PA_PER_BAR
from .style import DOUBLE_COLUMN_IN, add_note, new_figure, styled

# a recorded trace (dense samples): a thin black line over the computed one
MEASURED = dict(color="black", linewidth=0.7, alpha=0.85)


@styled
def experiment_figure(ds, traces=(), *, note: str = ""):
    """Overpressure at every probe of a run, each measured trace over its probe's computed one.

    Parameters
    ----------
    ds : xarray.Dataset
        The computed run.
    traces : sequence of shockbed.traces.Trace
        Measured traces (each drawn in the panel of its probe).
    note : str
        Text under the axes.

    Returns
    -------
    matplotlib.figure.Figure
    """
    probes = [str(p) for p in ds.probe.values]
    ncols = min(3, len(probes))
    nrows = int(np.ceil(len(probes) / ncols))
    fig, axes = new_figure(DOUBLE_COLUMN_IN, 1.9 * nrows + 0.6, nrows, ncols)
    p1 = float(ds.attrs["p1"])
    t_ms = np.asarray(ds["time"].values, dtype=float) * 1e3
    for k, ax in enumerate(axes.flat):
        if k >= len(probes):
            ax.set_visible(False)
            continue
        probe = probes[k]
        x_mm = float(ds["x_probe"].sel(probe=probe)) * 1e3
        p = (np.asarray(ds["pressure"].sel(probe=probe).values, float) - p1) / PA_PER_BAR
        ax.plot(t_ms, p, color="#0072B2", label="computed", gid=f"computed|{probe}")
        for tr in traces:
            if tr.probe == probe:
                ax.plot(tr.t * 1e3, (tr.absolute(p1) - p1) / PA_PER_BAR, **MEASURED,
                        label="measured", gid=f"measured|{probe}")
        ax.set_title(f"{probe} ({x_mm:g} mm)")
        if k % ncols == 0:
            ax.set_ylabel("p - p1 (bar)")
        if k >= len(probes) - ncols:
            ax.set_xlabel("t (ms)")
        if k == 0 or any(tr.probe == probe for tr in traces):
            ax.legend(loc="lower right")
    add_note(fig, note)
    return fig
