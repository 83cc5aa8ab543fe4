"""Rules of the studies (studies_*.smk): run the task of shockbed.studies.<study> named in
params."""
import importlib
import json
import os

# numba reads this when first imported; Snakemake only sets the OMP/MKL variables
os.environ["NUMBA_NUM_THREADS"] = str(snakemake.threads)

from shockbed.pipeline import logged  # noqa: E402

with logged(snakemake.log[0]):
    study = importlib.import_module(f"shockbed.studies.{snakemake.params.study}")
    study.task(snakemake.params.task, dict(snakemake.input.items()),
               dict(snakemake.output.items()), json.loads(snakemake.params.spec))
