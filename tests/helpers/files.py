"""Files the failure tests feed to the pipeline."""

import numpy as np
import xarray as xr

from shockbed.io import write_dataset


def truncated_run_file(folder):
    """A run file cut after its first 1000 bytes (a job killed mid-write), at
    ``folder/runs/N1_L022.nc``; returns its path."""
    good = write_dataset(xr.Dataset({"pressure": (("probe", "time"), np.ones((2, 4000)))},
                                    coords={"probe": ["G", "T4"], "time": np.arange(4000.0)}),
                         folder / "good.nc")
    bad = folder / "runs" / "N1_L022.nc"
    bad.parent.mkdir()
    bad.write_bytes(good.read_bytes()[:1000])
    return bad
