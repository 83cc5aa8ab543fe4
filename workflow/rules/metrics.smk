# Metrics tables (one row per run) and the claims ledger.

rule metrics:
    """{root}/metrics/{study}.csv: shockbed.metrics.run_metrics of every run of a study."""
    input:
        unpack(metrics_inputs),
    output:
        "{root}/metrics/{study}.csv",
    log:
        "{root}/logs/metrics/{study}.log",
    wildcard_constraints:
        study="|".join(runs.STUDIES),
    params:
        study=lambda wildcards: runs.STUDIES[wildcards.study],
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/metrics.py"


rule claims:
    """The claims ledger: each checkable statement of the paper against the runs."""
    input:
        # metrics tables + the shock-tube windows, the runs of the model levels the
        # model choice picked, Table 1, digitised points, code (common.smk)
        unpack(claims_inputs),
    output:
        csv=report("{root}/claims.csv", caption="../report/claims.rst", category="Claims"),
        md="{root}/claims.md",
    log:
        "{root}/logs/claims.log",
    params:
        digitised_dir=DIGITISED_DIR,
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/claims.py"
