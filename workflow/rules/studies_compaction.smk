# The compaction study: claims C1-C7 and X1 of the deformable-skeleton level (every reading)
# against the skeleton's physics: the stiffness (model.skeleton_wave_speed) in each option set
# of compaction_study.option_sets (named sets of deformable scene overrides: friction,
# viscosity, per-material stiffness, ...). Not inside `all` (cost): its own target
# `compaction_study`, and coarse inside `smoke`. The logic lives in
# shockbed.studies.compaction; the claims per option set and stiffness come from
# shockbed.claims.compaction_claims, the function the ledger uses at the default stiffness.


rule compaction_rigid:
    """The rigid model (the paper's) of one material and depth on the study grid: the
    reference every option set's deformable runs of that case are read against (run once,
    not once per option set)."""
    input:
        code=study_code("compaction"),
        table1=TABLE1,
    output:
        nc="{root}/studies/compaction/rigid/{material}_L{depth}.nc",
    log:
        "{root}/logs/studies/compaction/rigid/{material}_L{depth}.log",
    benchmark:
        "{root}/benchmarks/compaction_rigid/{material}_L{depth}.tsv"
    params:
        study="compaction",
        task="rigid",
        spec=model_spec(study_comp.spec_rigid, "material", "depth"),
    wildcard_constraints:
        depth=r"\d{3}",
    threads: 1
    resources:
        runtime=10,
        mem_mb=1000,
    run:
        jobs.study(input, output, params, log)


rule compaction_material:
    """The deformable level at every stiffness of one option set, one material, every depth
    of the set, against the shared rigid runs: run_metrics rows and wall times (one job per
    option set and material, so that both cores stay busy)."""
    input:
        code=study_code("compaction"),
        table1=TABLE1,
        moduli=_rel(study_comp.moduli_file()),
        rigid=lambda w: study_comp.rigid_files(cfg(w), w.root, w.option_set, w.material),
    output:
        csv="{root}/studies/compaction/{option_set}/{material}.csv",
    log:
        "{root}/logs/studies/compaction/{option_set}/{material}.log",
    benchmark:
        "{root}/benchmarks/compaction_material/{option_set}/{material}.tsv"
    params:
        study="compaction",
        task="material",
        spec=model_spec(study_comp.spec_material, "material", "option_set"),
    wildcard_constraints:
        option_set=r"[A-Za-z_][A-Za-z0-9_]*",
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule compaction_combine:
    """Claims against option set and stiffness (the ledger's function per point, every
    reading), the run table, C1's (c_N2, c_N4) region, the summary, the figures."""
    input:
        cases=lambda wildcards: study_comp.case_files(cfg(wildcards), wildcards.root),
        code=study_combine_code("compaction"),
    output:
        table=report("{root}/studies/compaction.csv", caption="../report/compaction.rst",
                     category="Model studies"),
        runs="{root}/studies/compaction_runs.csv",
        region="{root}/studies/compaction_c1_region.csv",
        md="{root}/studies/compaction.md",
        png=report("{root}/figures/compaction.png", caption="../report/compaction.rst",
                   category="Model studies"),
        pdf="{root}/figures/compaction.pdf",
        stiffness_png="{root}/figures/compaction_stiffness.png",
        stiffness_pdf="{root}/figures/compaction_stiffness.pdf",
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
