# Software of every rule under `snakemake --use-conda` (optional: without the flag the
# rules run in the environment that runs snakemake, where shockbed must be installed).
# The post-deploy script installs the package itself from the repository.
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python =3.11
  - numpy >=1.26
  - numba >=0.59
  - xarray >=2024.1
  - netcdf4 >=1.6
  - matplotlib >=3.8
  - pandas >=2.1
  - pip
