# Loaded automatically by snakemake (the workflow profile); keep it executor-neutral.
cores: 2
printshellcmds: true
rerun-incomplete: true
# the default ILP scheduler solves a MILP at every step: needless for short local jobs
scheduler: greedy
# Jobs run as threads of this one process (their rules' run: blocks): no interpreter start,
# imports or kernel-cache load per job; the compiled loops release the GIL
# (docs/performance.md, "The workflow's own cost").
force-use-threads: true
