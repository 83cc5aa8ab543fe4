"""Rule metrics: one row of shockbed.metrics.run_metrics per run file."""
from shockbed.pipeline import logged, metrics_csv

with logged(snakemake.log[0]):
    metrics_csv(snakemake.input.runs, snakemake.output[0], study=snakemake.params.study,
                references=snakemake.input.get("references"))
