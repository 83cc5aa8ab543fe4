# The compaction study: claims C1-C4 and X1 of the deformable-skeleton level against the
# skeleton stiffness (model.skeleton_wave_speed). Not inside `all` (cost): its own target
# `compaction_study`, and coarse inside `smoke`. The logic lives in
# shockbed.studies.compaction; the claims per stiffness come from
# shockbed.claims.compaction_claims, the function the ledger uses at the default stiffness.


rule compaction_material:
    """The rigid model and the deformable level at every stiffness, one material, every
    study depth: run_metrics rows and wall times."""
    input:
        code=study_code("compaction"),
        table1=TABLE1,
    output:
        csv="{root}/studies/compaction/{material}.csv",
    log:
        "{root}/logs/studies/compaction/{material}.log",
    benchmark:
        "{root}/benchmarks/compaction_material/{material}.tsv"
    params:
        study="compaction",
        task="material",
        spec=model_spec(study_comp.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule compaction_combine:
    """Claims against stiffness (the ledger's function per c_s), the run table, the figure."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/compaction/{m}.csv"
                                 for m in study_comp.study_config(cfg(wildcards))["materials"]],
        code=study_combine_code("compaction"),
    output:
        table=report("{root}/studies/compaction.csv", caption="../report/compaction.rst",
                     category="Model studies"),
        runs="{root}/studies/compaction_runs.csv",
        png=report("{root}/figures/compaction.png", caption="../report/compaction.rst",
                   category="Model studies"),
        pdf="{root}/figures/compaction.pdf",
    log:
        "{root}/logs/studies/compaction.log",
    benchmark:
        "{root}/benchmarks/compaction_combine.tsv"
    params:
        study="compaction",
        task="combine",
        spec=compaction_combine_spec,
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)
