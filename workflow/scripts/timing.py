"""Rule timing: the benchmark files of one output root summed by rule."""
from pathlib import Path

from shockbed.pipeline import logged, timing_csv

with logged(snakemake.log[0]):
    timing_csv(Path(snakemake.output[0]).parent / "benchmarks", snakemake.output[0])
