# One's own experiment: `snakemake -j2 experiment --config experiment=PATH`.
# The experiment file is loaded and checked in common.smk (EXPERIMENT), at parse time, so a
# bad file fails with one line before any job runs (shockbed.experiment.load).
if EXPERIMENT is not None:

    rule experiment_run:
        """One shot of the experiment: its scene in params (JSON), a run file."""
        input:
            code=SIM_CODE,
            experiment=config["experiment"],
            table1=TABLE1,
        output:
            f"{EXPERIMENT.output_dir}/runs/{{shot}}.nc",
        log:
            f"{EXPERIMENT.output_dir}/logs/{{shot}}.log",
        benchmark:
            f"{EXPERIMENT.output_dir}/benchmarks/experiment_run/{{shot}}.tsv"
        params:
            scene=lambda wildcards: EXPERIMENT.scene_json(wildcards.shot),
        threads: 1
        resources:
            runtime=30,
            mem_mb=1000,
        run:
            jobs.simulate(output, params, log)

    rule experiment_report:
        """Measured over computed per probe, metrics of both, the score table."""
        input:
            runs=[EXPERIMENT.run_path(s.id) for s in EXPERIMENT.shots],
            traces=EXPERIMENT.trace_files(),
            experiment=config["experiment"],
            code=EXPERIMENT_CODE,
        output:
            scores=EXPERIMENT.outputs()["scores"],
            metrics=EXPERIMENT.outputs()["metrics"],
            figures=EXPERIMENT.outputs()["figures"],
        log:
            f"{EXPERIMENT.output_dir}/logs/report.log",
        benchmark:
            f"{EXPERIMENT.output_dir}/benchmarks/experiment_report.tsv"
        run:
            jobs.experiment(input, output, log)


rule experiment:
    """The experiment of --config experiment=PATH: its runs, figures, metrics and scores."""
    input:
        experiment_outputs,
    localrule: True
