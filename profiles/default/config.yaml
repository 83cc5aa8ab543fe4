# Loaded automatically by snakemake (the workflow profile); keep it executor-neutral.
cores: 2
printshellcmds: true
rerun-incomplete: true
# the default ILP scheduler solves a MILP at every step: needless for short local jobs
scheduler: greedy
