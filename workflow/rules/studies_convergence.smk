# The convergence study (issue 18): the deformable level's readings on 1, 2, 4 and 8 cells/mm
# at each skeleton stiffness and option set, their observed order and whether the
# production grid (2 cells/mm) is converged. Not inside `all` (cost): its own target
# `convergence_study`. The logic lives in shockbed.studies.convergence; the readings come
# from shockbed.metrics (run_metrics, against_reference).

from shockbed.studies import convergence as study_conv

# bad values fail before any job (the schema cannot say which grid is the finest)
for _cfg in CONFIGS.values():
    if "convergence_study" in _cfg:
        study_conv.check(_cfg)


rule convergence_case:
    """One option set, material and depth: the rigid model and the deformable level at every
    stiffness, on every grid (run_metrics rows, against_reference, wall readings, cost)."""
    input:
        code=study_code("convergence"),
        table1=TABLE1,
    output:
        csv="{root}/studies/convergence/{option_set}_{material}_L{depth}.csv",
    log:
        "{root}/logs/studies/convergence/{option_set}_{material}_L{depth}.log",
    benchmark:
        "{root}/benchmarks/convergence_case/{option_set}_{material}_L{depth}.tsv"
    wildcard_constraints:
        option_set="[A-Za-z_][A-Za-z0-9_]*",
        material="N[0-9]+",
        depth="[0-9]+",
    params:
        study="convergence",
        task="case",
        spec=lambda wildcards: canonical_json(study_conv.spec_case(
            cfg(wildcards), wildcards.option_set, wildcards.material, wildcards.depth)),
    threads: 1
    resources:
        runtime=60,
        mem_mb=3000,
    run:
        jobs.study(input, output, params, log)


rule convergence_combine:
    """The convergence table (one row per reading and case), its markdown copy, the runs."""
    input:
        cases=lambda wildcards: study_conv.case_files(cfg(wildcards), wildcards.root),
        code=study_combine_code("convergence"),
    output:
        table="{root}/studies/convergence.csv",
        runs="{root}/studies/convergence_runs.csv",
        md="{root}/studies/convergence.md",
    log:
        "{root}/logs/studies/convergence.log",
    benchmark:
        "{root}/benchmarks/convergence_combine.tsv"
    params:
        study="convergence",
        task="combine",
        spec=lambda wildcards: canonical_json(study_conv.combine_spec(cfg(wildcards))),
    threads: 1
    localrule: True
    run:
        jobs.study(input, output, params, log)
