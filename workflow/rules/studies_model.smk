# Model studies of issue 5: the model hierarchy (which model each figure needs), the full
# shock tube (where the test time ends) and the input uncertainty (bands on figures 3, 5,
# 9-13). The logic lives in shockbed.studies.{hierarchy,shock_tube,uncertainty}; every rule
# passes its full spec (scenes included) as params, so that a config change reruns exactly
# the jobs it alters. The checkpoint `model_choice` decides the run files of the figures,
# the metrics tables and the claims (input functions in common.smk).
import json

for _root, _cfg in CONFIGS.items():
    try:
        study_hier.check(_cfg)
        study_tube.check(_cfg)
        study_unc.check(_cfg)
    except (KeyError, ValueError) as err:
        raise WorkflowError(f"config ({runs.VARIANTS[_root]} variant), model studies: {err}")

MODEL_STUDY_CODE = STUDY_CODE
MODEL_STUDY_FIGURE = [_rel(str(PKG / "figures" / n)) for n in ("model_studies.py", "style.py")]


wildcard_constraints:
    level=r"[a-z][a-z0-9]*",


# ------------------------------------------------------------------ hierarchy
rule model_hierarchy_material:
    """Every model level of one material at the study depths, against the full model."""
    input:
        code=MODEL_STUDY_CODE,
        table1=TABLE1,
    output:
        csv="{root}/studies/hierarchy/{material}.csv",
    log:
        "{root}/logs/studies/hierarchy/{material}.log",
    params:
        study="hierarchy",
        task="material",
        spec=model_spec(study_hier.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


checkpoint model_choice:
    """The hierarchy table, the model level of every figure (from the table alone) and the
    study's figure."""
    input:
        cases=lambda wildcards: [f"{wildcards.root}/studies/hierarchy/{m}.csv"
                                 for m in study_hier.study_config(cfg(wildcards))["materials"]],
        code=MODEL_STUDY_FIGURE + [_rel(str(PKG / "studies" / "hierarchy.py"))],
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
    params:
        study="hierarchy",
        task="combine",
        spec=model_combine_spec,
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


rule simulate_level:
    """A production run at a model level other than the full model: a level a figure chose,
    or the deformable skeleton (every material and depth: figures 5, 7-13, the claims)."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/runs_{level}/{material}_L{depth}.nc",
    log:
        "{root}/logs/runs_{level}/{material}_L{depth}.log",
    params:
        scene=level_scene_json,
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


rule simulate_field_level:
    """A field run (figure 6) at a model level: the deformable skeleton's field runs."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/field_{level}/{material}_L{depth}.nc",
    log:
        "{root}/logs/field_{level}/{material}_L{depth}.log",
    params:
        scene=level_field_json,
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


rule simulate_sweep_level:
    """A permeability-sweep point at a model level other than the full model (figure 3)."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/sweep_{level}/f{index}.nc",
    log:
        "{root}/logs/sweep_{level}/f{index}.log",
    params:
        scene=level_sweep_json,
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


# ------------------------------------------------------------------ shock tube
rule shock_tube_case:
    """The short scene and the full shock tube of one case, on one grid."""
    input:
        code=MODEL_STUDY_CODE,
        table1=TABLE1,
    output:
        nc="{root}/studies/shock_tube/{material}_L{depth}.nc",
    log:
        "{root}/logs/studies/shock_tube/{material}_L{depth}.log",
    params:
        study="shock_tube",
        task="case",
        spec=model_spec(study_tube.spec_case, "material", "depth"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


rule shock_tube:
    """Where the short scene and the full tube part (the test time), and what it means
    for claims R2, R3, S2."""
    input:
        cases=lambda wildcards: [study_tube.case_path(wildcards.root, m, d)
                                 for m, d in study_tube.cases(cfg(wildcards))],
        code=MODEL_STUDY_FIGURE + [_rel(str(PKG / "studies" / "shock_tube.py"))],
    output:
        csv=report("{root}/studies/shock_tube.csv", caption="../report/shock_tube.rst",
                   category="Model studies"),
        claims="{root}/studies/shock_tube_claims.csv",
        png=report("{root}/figures/shock_tube.png", caption="../report/shock_tube.rst",
                   category="Model studies"),
        pdf="{root}/figures/shock_tube.pdf",
    log:
        "{root}/logs/studies/shock_tube.log",
    params:
        study="shock_tube",
        task="combine",
        spec=partial(model_note_spec, section="shock_tube"),
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


# ------------------------------------------------------------------ uncertainty
rule uncertainty_material:
    """One-at-a-time input perturbations of one material at the study depths."""
    input:
        code=MODEL_STUDY_CODE,
        table1=TABLE1,
    output:
        csv="{root}/studies/uncertainty/{material}.csv",
        nc="{root}/studies/uncertainty/{material}_traces.nc",
    log:
        "{root}/logs/studies/uncertainty/{material}.log",
    params:
        study="uncertainty",
        task="material",
        spec=model_spec(study_unc.spec_material, "material"),
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


rule uncertainty:
    """Bands (RSS of one-at-a-time deltas) and the sensitivity ranking."""
    input:
        cases=lambda wildcards: [study_unc.material_paths(wildcards.root, m)["csv"]
                                 for m in study_unc.study_config(cfg(wildcards))["materials"]],
        code=MODEL_STUDY_FIGURE + [_rel(str(PKG / "studies" / "uncertainty.py"))],
    output:
        bands="{root}/studies/uncertainty_bands.csv",
        sensitivity=report("{root}/studies/sensitivity.csv", caption="../report/uncertainty.rst",
                           category="Model studies"),
        png=report("{root}/figures/sensitivity.png", caption="../report/uncertainty.rst",
                   category="Model studies"),
        pdf="{root}/figures/sensitivity.pdf",
    log:
        "{root}/logs/studies/uncertainty.log",
    params:
        study="uncertainty",
        task="combine",
        spec=partial(model_note_spec, section="uncertainty"),
    threads: 1
    localrule: True
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/study_model.py"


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
