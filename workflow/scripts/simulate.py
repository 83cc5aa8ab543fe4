"""Rules simulate*: run the scene in params and write its netCDF file."""
import os

# numba reads this when first imported; Snakemake only sets the OMP/MKL variables
os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)

from shockbed.pipeline import logged, run_one  # noqa: E402

with logged(snakemake.log[0]):
    run_one(snakemake.params.scene, snakemake.output[0])
