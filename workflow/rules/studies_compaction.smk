# The compaction study of issue 11: claims C1-C4 and X1 of the deformable-skeleton level
# against the skeleton stiffness (model.skeleton_wave_speed). Not inside `all` (cost): its
# own target `compaction_study`, and coarse inside `smoke`. The logic lives in
# shockbed.studies.compaction; the claims per stiffness come from
# shockbed.claims.compaction_claims, the function the ledger uses at the default stiffness.
import json

from shockbed.studies import compaction as study_comp

for _root, _cfg in CONFIGS.items():
    try:
        study_comp.check(_cfg)
    except (KeyError, ValueError) as err:
        raise WorkflowError(f"config ({runs.VARIANTS[_root]} variant), compaction study: {err}")

NOTE_SKELETON = ("Beyond the paper: the deformable-skeleton level (moving grains, intergranular "
                 "stress); its skeleton wave speed c_s is ASSUMED, the values on the x axes; the "
                 "rigid model is the paper's.")
COMPACTION_FIGURE = [_rel(str(PKG / "figures" / n)) for n in ("compaction.py", "style.py")]



rule compaction_material:
    """The rigid model and the deformable level at every stiffness, one material, every
    study depth: run_metrics rows and wall times."""
    input:
        code=STUDY_CODE,
        table1=TABLE1,
    output:
        csv="{root}/studies/compaction/{material}.csv",
    log:
        "{root}/logs/studies/compaction/{material}.log",
    params:
        study="compaction",
        task="material",
        spec=model_spec(study_comp.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


rule compaction_combine:
    """Claims against stiffness (the ledger's function per c_s), the run table, the figure."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/compaction/{m}.csv"
                                 for m in study_comp.study_config(cfg(wildcards))["materials"]],
        code=COMPACTION_FIGURE + [_rel(str(PKG / "studies" / "compaction.py")),
                                  *CLAIMS_MODULES],
    output:
        table=report("{root}/studies/compaction.csv", caption="../report/compaction.rst",
                     category="Model studies"),
        runs="{root}/studies/compaction_runs.csv",
        png=report("{root}/figures/compaction.png", caption="../report/compaction.rst",
                   category="Model studies"),
        pdf="{root}/figures/compaction.pdf",
    log:
        "{root}/logs/studies/compaction.log",
    params:
        study="compaction",
        task="combine",
        # the default stiffness and the figure note
        spec=lambda wildcards: json.dumps(
            {**study_comp.combine_spec(cfg(wildcards)),
             "note": f"{_study_note(wildcards, 'compaction_study')} {NOTE_SKELETON}"},
            sort_keys=True),
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"
