# Metrics tables (one row per run) and the claims ledger.

rule metrics:
    """{root}/metrics/{table}.csv: shockbed.metrics.run_metrics of every run of a table."""
    input:
        unpack(metrics_inputs),
    output:
        "{root}/metrics/{table}.csv",
    log:
        "{root}/logs/metrics/{table}.log",
    benchmark:
        "{root}/benchmarks/metrics/{table}.tsv"
    wildcard_constraints:
        table="|".join(runs.METRICS_TABLES),
    params:
        study=lambda wildcards: runs.METRICS_TABLES[wildcards.table],
    threads: 1
    localrule: True
    run:
        jobs.metrics(input, output, params, log)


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
    benchmark:
        "{root}/benchmarks/claims.tsv"
    params:
        digitised_dir=DIGITISED_DIR,
    threads: 1
    localrule: True
    run:
        jobs.claims(input, output, params, log)

