"""Datasets to and from CF-style netCDF files, tables to CSV; every file written atomically."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path

import xarray as xr

from .threads import NETCDF_LOCK

CONVENTIONS = "CF-1.10"


class DatasetReadError(OSError):
    """A run file exists but cannot be read (truncated or not netCDF): one line says which."""

# units and long names of every variable a run can hold
VARIABLES = {
    "time": ("s", "time since the incident shock reached the layer surface", "time"),
    "time_field": ("s", "time of the pressure-field snapshots (same origin as time)", "time"),
    "x_probe": ("m", "probe distance from the end-wall", None),
    "x": ("m", "distance from the end-wall of the field cell centres", None),
    "probe": ("1", "transducer name (paper figure 1)", None),
    "pressure": ("Pa", "absolute gas pressure at the probe", "air_pressure"),
    "temperature": ("K", "gas temperature at the probe", "air_temperature"),
    "velocity": ("m s-1", "interstitial gas velocity at the probe, positive away from the end-wall", None),
    "pressure_field": ("Pa", "absolute gas pressure in the tube", "air_pressure"),
    "wall_stress": ("Pa", "total normal stress on the end-wall, gas pressure plus "
                          "intergranular stress (T5, the unscreened transducer)", None),
    "wall_porosity": ("1", "porosity (gas volume fraction) of the granular bed in the cell at "
                           "the end-wall (1 when the grains have left it)", None),
    "wall_max_packing": ("1", "largest solid fraction phi_m the grains in the cell at the "
                              "end-wall have reached (plastic skeleton law; 0 without grains)",
                         None),
    "porosity_field": ("1", "porosity (gas volume fraction) in the tube", None),
    "face": ("1", "face of the granular bed: near (nearest the end-wall) or far", None),
    "layer_faces": ("m", "distance from the end-wall of the granular bed's near and far face "
                         "(where the solid fraction crosses half the bed's densest packing "
                         "of the moment, interpolated linearly between cell centres)", None),
}


def annotate(ds: xr.Dataset) -> xr.Dataset:
    """Add CF attributes (units, long_name, standard_name) and global conventions.

    Raises
    ------
    KeyError
        If the dataset holds a variable without known units: every variable
        written must carry them.
    """
    for name in list(ds.variables):
        units, long_name, standard = VARIABLES[name]
        attrs = {"long_name": long_name}
        if name not in ("probe", "face"):
            attrs["units"] = units
        if standard:
            attrs["standard_name"] = standard
        ds[name].attrs.update(attrs)
    ds.attrs.setdefault("Conventions", CONVENTIONS)
    ds.attrs.setdefault("featureType", "timeSeries")
    ds["probe"].attrs["cf_role"] = "timeseries_id"
    return ds


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; move it into place only on success.

    Every output of the package is written this way, so a killed or failed
    job never leaves a file that looks complete: on an exception the
    temporary file is removed and ``path`` is untouched.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        os.chmod(tmp, 0o644)       # mkstemp makes files 0600
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_dataset(ds: xr.Dataset, path) -> Path:
    """Write a run ``ds``, with its CF attributes (:func:`annotate`), to netCDF4 at ``path``
    atomically (see :func:`atomic_output`)."""
    annotate(ds)
    return write_netcdf(ds, path)


def write_netcdf(ds: xr.Dataset, path) -> Path:
    """Write any Dataset to netCDF4 at ``path`` atomically, as it is (the studies' own
    files, whose variables are not those of a run: :func:`write_dataset` annotates runs)."""
    with atomic_output(path) as tmp, NETCDF_LOCK:
        ds.to_netcdf(tmp, format="NETCDF4", engine="netcdf4")
    return Path(path)


def write_csv(df, path) -> Path:
    """Write a DataFrame to CSV at ``path`` atomically, without the index."""
    with atomic_output(path) as tmp:
        df.to_csv(tmp, index=False)
    return Path(path)


def load_netcdf(path) -> xr.Dataset:
    """Any netCDF file fully into memory, as :func:`xarray.load_dataset` decodes it (the
    studies' own files), under the process-wide netCDF lock."""
    with NETCDF_LOCK:
        return xr.load_dataset(path)


def read_dataset(path) -> xr.Dataset:
    """Open a run file fully into memory (time stays a float in seconds).

    Raises
    ------
    FileNotFoundError
        If there is no file at ``path``.
    DatasetReadError
        If the file cannot be read (truncated, say, by a job killed while writing
        it outside :func:`atomic_output`): the message names the file and says to
        delete it and rerun.
    """
    if not Path(path).is_file():
        raise FileNotFoundError(f"{path}: no such run file")
    try:
        with NETCDF_LOCK, xr.open_dataset(path, decode_timedelta=False) as ds:
            return ds.load()
    except (OSError, ValueError, RuntimeError) as exc:
        raise DatasetReadError(f"{path}: cannot be read as a netCDF run file (truncated or "
                               f"not netCDF: {type(exc).__name__}); delete it and rerun") from exc
