"""Rule experiment_report: figures, metrics and scores of the configured experiment."""
from shockbed.experiment import load, report
from shockbed.pipeline import logged

with logged(snakemake.log[0]):
    exp = load(snakemake.input.experiment)
    report(exp, dict(zip([s.id for s in exp.shots], snakemake.input.runs)),
           {"scores": snakemake.output.scores, "metrics": snakemake.output.metrics,
            "figures": list(snakemake.output.figures)})
