# Model studies: the model hierarchy (which model each figure needs), the full shock tube
# (where the test time ends) and the input uncertainty (bands on figures 3, 5, 9-13). The
# logic lives in shockbed.studies.{hierarchy,shock_tube,uncertainty}; every rule passes its
# full spec (scenes included) as params, so that a config change reruns exactly the jobs it
# alters. The checkpoint `model_choice` decides the run files of the figures, the metrics
# tables and the claims (input functions in common.smk); the runs at its model levels are
# rules simulate_*level (simulate.smk). All jobs run shockbed.jobs.study.


# ------------------------------------------------------------------ hierarchy
# The models beyond the paper's (model_studies.beyond: the deformable skeleton) are reported,
# never chosen: the checkpoint reads only the levels that can be chosen, and the beyond
# rows come from their production runs ({root}/runs_<level>/, the same scenes) in rules
# of their own, so that no figure's DAG waits for a deformable run.
rule model_hierarchy_material:
    """Every model level of one material at the study depths, against the full model
    (and the full model's traces, for the models beyond the paper's)."""
    input:
        code=study_code("hierarchy"),
        table1=TABLE1,
    output:
        csv="{root}/studies/hierarchy/{material}.csv",
        reference="{root}/studies/hierarchy/{material}_full.nc",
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


rule model_hierarchy_beyond:
    """A model beyond the paper's on one material: its production runs against the full
    model's study runs."""
    input:
        unpack(lambda wildcards: study_hier.beyond_inputs(
            cfg(wildcards), wildcards.root, wildcards.material, wildcards.level)),
        code=study_code("hierarchy"),
    output:
        csv="{root}/studies/hierarchy/{material}_{level}.csv",
    log:
        "{root}/logs/studies/hierarchy/{material}_{level}.log",
    benchmark:
        "{root}/benchmarks/model_hierarchy_beyond/{material}_{level}.tsv"
    params:
        study="hierarchy",
        task="beyond",
        spec=model_spec(study_hier.spec_beyond, "material", "level"),
    threads: 1
    resources:
        runtime=10,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


checkpoint model_choice:
    """The model level of every figure, from the hierarchy table of the levels that can
    be chosen."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/hierarchy/{m}.csv"
                                 for m in study_hier.study_config(cfg(wildcards))["materials"]],
        code=study_code("hierarchy"),     # it draws nothing: a figure's code is not its input
    output:
        choice="{root}/studies/model_choice.csv",
    log:
        "{root}/logs/studies/model_choice.log",
    benchmark:
        "{root}/benchmarks/model_choice.tsv"
    params:
        study="hierarchy",
        task="choose",
        spec=model_combine_spec,
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


rule model_hierarchy_report:
    """The hierarchy table with the models beyond the paper's, their table per figure
    (skeleton_needed), the summary and the study's figure."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/hierarchy/{m}.csv"
                                 for m in study_hier.study_config(cfg(wildcards))["materials"]],
        beyond=lambda wildcards: study_hier.beyond_paths(cfg(wildcards), wildcards.root),
        choice="{root}/studies/model_choice.csv",
        code=study_combine_code("hierarchy"),
    output:
        study=report("{root}/studies/model_hierarchy.csv", caption="../report/model_hierarchy.rst",
                     category="Model studies"),
        beyond="{root}/studies/model_beyond.csv",
        summary="{root}/studies/model_hierarchy_summary.csv",
        png=report("{root}/figures/model_hierarchy.png", caption="../report/model_hierarchy.rst",
                   category="Model studies"),
        pdf="{root}/figures/model_hierarchy.pdf",
    log:
        "{root}/logs/studies/model_hierarchy.log",
    benchmark:
        "{root}/benchmarks/model_hierarchy_report.tsv"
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
