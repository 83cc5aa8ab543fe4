# Numerical studies (not figures of the paper): work-precision and stability. The logic
# lives in shockbed.studies (inputs, specs, targets); every rule passes its full spec
# (scenes included) as canonical JSON params, so that a config change reruns exactly the
# jobs it alters. Named targets `work_precision` and `stability` build the production
# outputs. All jobs run shockbed.jobs.study, which calls <study>.task().


rule wp_reference:
    """Work-precision reference of one material: the production scheme on the finest grid."""
    input:
        code=study_code("work_precision"),
        table1=TABLE1,
    output:
        nc="{root}/studies/work_precision/reference_{material}.nc",
    log:
        "{root}/logs/studies/work_precision/reference_{material}.log",
    benchmark:
        "{root}/benchmarks/wp_reference/{material}.tsv"
    params:
        study="work_precision",
        task="reference",
        spec=lambda w: study_wp.spec_json(study_wp.spec_reference(cfg(w), w.material)),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule wp_case:
    """Every method on every grid of one case (a material, or Sod), errors and wall times."""
    input:
        unpack(lambda w: study_wp.case_inputs(w.root, w.case)),
        code=study_code("work_precision"),
        table1=TABLE1,
    output:
        csv="{root}/studies/work_precision/{case}.csv",
    log:
        "{root}/logs/studies/work_precision/{case}.log",
    benchmark:
        "{root}/benchmarks/wp_case/{case}.tsv"
    wildcard_constraints:
        case=r"sod|N[1-5]",
    params:
        study="work_precision",
        task="case",
        spec=lambda w: study_wp.spec_json(study_wp.spec_case(cfg(w), w.case)),
    threads: 1
    resources:
        runtime=40,
        mem_mb=2000,
    run:
        jobs.study(input, output, params, log)


rule wp_column:
    """Numerical check of the far-reflection timing: the study's column against the long one."""
    input:
        code=study_code("work_precision"),
        table1=TABLE1,
    output:
        json="{root}/studies/work_precision/column_check.json",
    log:
        "{root}/logs/studies/work_precision/column_check.log",
    benchmark:
        "{root}/benchmarks/wp_column.tsv"
    params:
        study="work_precision",
        task="column",
        spec=lambda w: study_wp.spec_json(study_wp.spec_column(cfg(w))),
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    run:
        jobs.study(input, output, params, log)


rule wp_combine:
    """The work-precision table, figure (error against wall time) and summary."""
    input:
        unpack(lambda w: study_wp.combine_inputs(cfg(w), w.root)),
        code=study_combine_code("work_precision"),
    output:
        csv=report("{root}/studies/work_precision.csv", caption="../report/work_precision.rst",
                   category="Numerical studies", labels={"study": "work-precision table",
                                                         "variant": "{root}"}),
        md="{root}/studies/work_precision_summary.md",
        png=report("{root}/figures/work_precision.png", caption="../report/work_precision.rst",
                   category="Numerical studies", labels={"study": "work-precision",
                                                         "variant": "{root}"}),
        pdf="{root}/figures/work_precision.pdf",
    log:
        "{root}/logs/studies/work_precision.log",
    benchmark:
        "{root}/benchmarks/wp_combine.tsv"
    params:
        study="work_precision",
        task="combine",
        spec=lambda w: study_wp.spec_json(study_wp.spec_combine(
            cfg(w), pipeline.figure_note(cfg(w), variant(w)))),
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


rule stability_part:
    """One part of the stability study (cfl, sources, interface, mach): classified runs."""
    input:
        code=study_code("stability"),
        table1=TABLE1,
    output:
        csv="{root}/studies/stability/{part}.csv",
    log:
        "{root}/logs/studies/stability/{part}.log",
    benchmark:
        "{root}/benchmarks/stability_part/{part}.tsv"
    wildcard_constraints:
        part="|".join(study_stability.PARTS),
    params:
        study="stability",
        task=lambda wildcards: wildcards.part,
        spec=lambda w: study_stability.spec_json(study_stability.spec_part(cfg(w), w.part)),
    threads: 1
    resources:
        runtime=30,
        mem_mb=1000,
    run:
        jobs.study(input, output, params, log)


rule stability_combine:
    """The stability table and map (stable / oscillating / failed)."""
    input:
        parts=expand("{{root}}/studies/stability/{part}.csv", part=study_stability.PARTS),
        code=study_combine_code("stability"),
    output:
        csv=report("{root}/studies/stability.csv", caption="../report/stability.rst",
                   category="Numerical studies", labels={"study": "stability table",
                                                         "variant": "{root}"}),
        png=report("{root}/figures/stability.png", caption="../report/stability.rst",
                   category="Numerical studies", labels={"study": "stability",
                                                         "variant": "{root}"}),
        pdf="{root}/figures/stability.pdf",
    log:
        "{root}/logs/studies/stability.log",
    benchmark:
        "{root}/benchmarks/stability_combine.tsv"
    params:
        study="stability",
        task="combine",
        spec=lambda w: study_stability.spec_json(study_stability.spec_combine(
            cfg(w), pipeline.figure_note(cfg(w), variant(w)))),
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)


rule work_precision:
    """Named target: the production work-precision study."""
    input:
        study_wp.targets(CONFIGS["results"], "results"),
    localrule: True


rule stability:
    """Named target: the production stability study."""
    input:
        study_stability.targets(CONFIGS["results"], "results"),
    localrule: True
