#!/usr/bin/env bash
# Run by snakemake --use-conda once, in the new environment, from the working directory
# (the repository root): install the shockbed package itself.
set -euo pipefail
python -m pip install --no-deps -e .
