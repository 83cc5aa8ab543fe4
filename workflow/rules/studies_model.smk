# Model studies: the model hierarchy (which model each figure needs), the full shock tube
# (where the test time ends) and the input uncertainty (bands on figures 3, 5, 9-13). The
# logic lives in shockbed.studies.{hierarchy,shock_tube,uncertainty}; every rule passes its
# full spec (scenes included) as params, so that a config change reruns exactly the jobs it
# alters. The checkpoint `model_choice` decides the run files of the figures, the metrics
# tables and the claims (input functions in common.smk); the runs at its model levels are
# rules simulate_*level (simulate.smk). All jobs run shockbed.jobs.study.


# ------------------------------------------------------------------ hierarchy
rule model_hierarchy_material:
    """Every model level of one material at the study depths, against the full model."""
    input:
        code=study_code("hierarchy"),
        table1=TABLE1,
    output:
        csv="{root}/studies/hierarchy/{material}.csv",
    log:
        "{root}/logs/studies/hierarchy/{material}.log",
    benchmark:
        "{root}/benchmarks/model_hierarchy_material/{material}.tsv"
    params:
        study="hierarchy",
        task="material",
        spec=model_spec(study_hier.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


checkpoint model_choice:
    """The hierarchy table, the model level of every figure (from the table alone) and the
    study's figure."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/hierarchy/{m}.csv"
                                 for m in study_hier.study_config(cfg(wildcards))["materials"]],
        code=study_combine_code("hierarchy"),
    output:
        study=report("{root}/studies/model_hierarchy.csv", caption="../report/model_hierarchy.rst",
                     category="Model studies"),
        choice="{root}/studies/model_choice.csv",
        summary="{root}/studies/model_hierarchy_summary.csv",
        png=report("{root}/figures/model_hierarchy.png", caption="../report/model_hierarchy.rst",
                   category="Model studies"),
        pdf="{root}/figures/model_hierarchy.pdf",
    log:
        "{root}/logs/studies/model_choice.log",
    benchmark:
        "{root}/benchmarks/model_choice.tsv"
    params:
        study="hierarchy",
        task="combine",
        spec=model_combine_spec,
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


# ------------------------------------------------------------------ shock tube
rule shock_tube_case:
    """The short scene and the full shock tube of one case, on one grid."""
    input:
        code=study_code("shock_tube"),
        table1=TABLE1,
    output:
        nc="{root}/studies/shock_tube/{material}_L{depth}.nc",
    log:
        "{root}/logs/studies/shock_tube/{material}_L{depth}.log",
    benchmark:
        "{root}/benchmarks/shock_tube_case/{material}_L{depth}.tsv"
    params:
        study="shock_tube",
        task="case",
        spec=model_spec(study_tube.spec_case, "material", "depth"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule shock_tube:
    """Where the short scene and the full tube part (the test time), and what it means
    for claims R2, R3, S2."""
    input:
        cases=lambda wildcards: [study_tube.case_path(wildcards.root, m, d)
                                 for m, d in study_tube.cases(cfg(wildcards))],
        code=study_combine_code("shock_tube"),
    output:
        csv=report("{root}/studies/shock_tube.csv", caption="../report/shock_tube.rst",
                   category="Model studies"),
        claims="{root}/studies/shock_tube_claims.csv",
        png=report("{root}/figures/shock_tube.png", caption="../report/shock_tube.rst",
                   category="Model studies"),
        pdf="{root}/figures/shock_tube.pdf",
    log:
        "{root}/logs/studies/shock_tube.log",
    benchmark:
        "{root}/benchmarks/shock_tube.tsv"
    params:
        study="shock_tube",
        task="combine",
        spec=partial(model_note_spec, section="shock_tube"),
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


# ------------------------------------------------------------------ uncertainty
rule uncertainty_material:
    """One-at-a-time input perturbations of one material at the study depths."""
    input:
        code=study_code("uncertainty"),
        table1=TABLE1,
    output:
        csv="{root}/studies/uncertainty/{material}.csv",
        nc="{root}/studies/uncertainty/{material}_traces.nc",
    log:
        "{root}/logs/studies/uncertainty/{material}.log",
    benchmark:
        "{root}/benchmarks/uncertainty_material/{material}.tsv"
    params:
        study="uncertainty",
        task="material",
        spec=model_spec(study_unc.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule uncertainty:
    """Bands (RSS of one-at-a-time deltas) and the sensitivity ranking."""
    input:
        cases=lambda wildcards: [study_unc.material_paths(wildcards.root, m)["csv"]
                                 for m in study_unc.study_config(cfg(wildcards))["materials"]],
        code=study_combine_code("uncertainty"),
    output:
        bands="{root}/studies/uncertainty_bands.csv",
        sensitivity=report("{root}/studies/sensitivity.csv", caption="../report/uncertainty.rst",
                           category="Model studies"),
        png=report("{root}/figures/sensitivity.png", caption="../report/uncertainty.rst",
                   category="Model studies"),
        pdf="{root}/figures/sensitivity.pdf",
    log:
        "{root}/logs/studies/uncertainty.log",
    benchmark:
        "{root}/benchmarks/uncertainty.tsv"
    params:
        study="uncertainty",
        task="combine",
        spec=partial(model_note_spec, section="uncertainty"),
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


# ------------------------------------------------------------------ named targets
rule model_hierarchy:
    """The production model-hierarchy study: results/studies/model_hierarchy.csv and figure."""
    input:
        study_hier.targets(CONFIGS["results"], "results"),
    localrule: True


rule shock_tube_study:
    """The production shock-tube comparison."""
    input:
        study_tube.targets(CONFIGS["results"], "results"),
    localrule: True


rule uncertainty_study:
    """The production uncertainty bands and sensitivity table."""
    input:
        study_unc.targets(CONFIGS["results"], "results"),
    localrule: True
