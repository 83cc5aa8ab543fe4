# Included first: config validation, the two output roots, code inputs, input functions.
import json
import os
from functools import partial
from pathlib import Path

from snakemake.utils import validate

try:
    import shockbed
    from shockbed import pipeline, runs
except ImportError as err:  # the rules' scripts import it too
    raise WorkflowError(
        "the shockbed package is not importable: run `pip install -e .` in the repository "
        f"(in the environment that runs snakemake) first ({err})"
    )


validate(config, "../schemas/config.schema.yaml")

# One config per output root: production as written, smoke with `smoke:` merged over it.
# Both are validated and every scene is built here, so a bad value fails before any job.
CONFIGS = {}
for _root, _variant in runs.VARIANTS.items():
    CONFIGS[_root] = runs.variant_config(config, _variant)
    validate(CONFIGS[_root], "../schemas/config.schema.yaml")
    try:
        runs.check_config(CONFIGS[_root])
    except ValueError as err:
        raise WorkflowError(f"config ({_variant} variant): {err}")


wildcard_constraints:
    root="|".join(runs.VARIANTS),
    material="N[1-5]",
    depth=r"\d{3}",
    index=r"\d{2}",
    tag=r"[mp]\d{2}",


def _rel(path):
    """Path relative to the working directory when below it (keeps rules portable)."""
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


# The package code each kind of step runs: editing it reruns exactly those steps
# (Snakemake does not see changes of imported modules by itself). The simulations
# depend on every module except those that only post-process or drive the workflow
# (their scene reaches them through params); post-processing depends on its own
# modules and on pipeline.py, which calls them, and runs.py (run-file paths).
PKG = Path(shockbed.__file__).resolve().parent
_POST = {"pipeline.py", "runs.py", "cli.py", "bench.py", "experiment.py",
         "traces.py", "compare.py"}
SIM_CODE = sorted(_rel(str(p)) for p in PKG.rglob("*.py")
                  if not {"figures", "studies", "metrics", "claims"} & set(p.relative_to(PKG).parts)
                  and p.name not in _POST)
METRICS_PKG = sorted(_rel(str(p)) for p in (PKG / "metrics").glob("*.py"))
# the study jobs also run the study modules (and the metrics they compare)
STUDY_CODE = SIM_CODE + METRICS_PKG + \
    sorted(_rel(str(p)) for p in (PKG / "studies").glob("*.py"))
_PIPELINE = [_rel(str(PKG / "pipeline.py")), _rel(str(PKG / "runs.py"))]
METRICS_CODE = [*METRICS_PKG, *_PIPELINE]
CLAIMS_MODULES = sorted(_rel(str(p)) for p in (PKG / "claims").glob("*.py"))
CLAIMS_CODE = [*CLAIMS_MODULES, *_PIPELINE]
FIGURE_CODE = sorted(_rel(str(p)) for p in (PKG / "figures").glob("*.py")) + METRICS_CODE
MODEL_FIGURE_CODE = [_rel(str(PKG / "studies" / n)) for n in ("hierarchy.py", "uncertainty.py")]
# the materials file the runs read: Table 1, or the config's scene.layer.materials_file
TABLE1 = (config["scene"].get("layer") or {}).get("materials_file") or _rel(str(runs.table1_path()))
DIGITISED_DIR = "data/digitised"
DIGITISED = sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.csv")) + \
    sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.json"))


def cfg(wildcards):
    """The variant config of a job's output root."""
    return CONFIGS[wildcards.root]


def variant(wildcards):
    return runs.VARIANTS[wildcards.root]


# ---- params and input functions of the rules (wildcards -> values); the rule files
# hold rules only. Scenes are passed as canonical JSON so that params-based rerun
# detection sees every change of a run's scene and nothing else.
def scene_run(wildcards):
    """params.scene of rule simulate."""
    return runs.scene_json(
        runs.scene_for(cfg(wildcards), wildcards.material, int(wildcards.depth)))


def scene_sweep(wildcards):
    """params.scene of rule simulate_sweep."""
    return runs.scene_json(runs.sweep_scene(cfg(wildcards), int(wildcards.index)))


def scene_field(wildcards):
    """params.scene of rule simulate_field."""
    return runs.scene_json(
        runs.field_scene(cfg(wildcards), wildcards.material, int(wildcards.depth)))


def scene_porosity(wildcards):
    """params.scene of rule simulate_porosity."""
    return runs.scene_json(runs.porosity_scene(
        cfg(wildcards), wildcards.material, wildcards.tag, int(wildcards.depth)))


# ---- model levels (issue 5). The hierarchy study's checkpoint `model_choice` writes
# {root}/studies/model_choice.csv (one model level per figure, chosen from the study's
# numbers by shockbed.studies.hierarchy.choose); the figures, the metrics tables and the
# claims take their run files from it. Run files of a level other than the full model
# live under {root}/runs_{level}/ and {root}/sweep_{level}/ (rules in studies_model.smk).
from shockbed.studies import hierarchy as study_hier
from shockbed.studies import shock_tube as study_tube
from shockbed.studies import uncertainty as study_unc


def model_choice_path(root):
    return f"{root}/studies/model_choice.csv"


def model_choice(wildcards):
    """(figure -> level, choice file) of the job's root, through the checkpoint."""
    path = checkpoints.model_choice.get(root=wildcards.root).output.choice
    return study_hier.read_choice(path), path


def run_sets(wildcards):
    choice, path = model_choice(wildcards)
    return study_hier.run_sets(cfg(wildcards), wildcards.root, choice), path


def metrics_inputs(wildcards):
    """Inputs of the metrics rule (the run files of one study, the metrics code and, for
    the runs and the sweep, the model choice that picked their levels). The deformable
    table holds every deformable production run, whatever the choice."""
    if wildcards.study == "porosity":
        return {"runs": runs.porosity_targets(cfg(wildcards), wildcards.root),
                "code": METRICS_CODE}
    if wildcards.study == runs.DEFORMABLE:
        # the rigid runs of the same cases: the deformable T4's rate over their sections (C3)
        return {"runs": runs.deformable_targets(cfg(wildcards), wildcards.root),
                "references": runs.run_targets(cfg(wildcards), wildcards.root),
                "code": METRICS_CODE}
    sets, path = run_sets(wildcards)
    return {"runs": sets[wildcards.study], "choice": path,
            "code": METRICS_CODE + [_rel(str(PKG / "studies" / "hierarchy.py"))]}


def claims_inputs(wildcards):
    """Inputs of the claims rule: metrics tables, the runs they came from, Table 1, the
    digitised points, the shock-tube windows of claims R2, R3, S2, and the code."""
    sets, path = run_sets(wildcards)
    root = wildcards.root
    return {"tables": [f"{root}/metrics/{s}.csv" for s in runs.STUDIES]
            + [study_tube.claims_path(root)],
            "runs": sets["runs"], "table1": TABLE1, "digitised": DIGITISED,
            "choice": path, "code": CLAIMS_CODE}


def figure_job_inputs(wildcards, number):
    """Inputs of the plot_figNN rules (runs that figure reads at its model level, the
    model choice, the uncertainty bands of figures 3, 5, 9-13, code, digitised points)."""
    sets, path = run_sets(wildcards)
    out = {**sets["figures"][number], "choice": path, "code": FIGURE_CODE + MODEL_FIGURE_CODE,
           "digitised": DIGITISED}
    out.update(study_unc.band_inputs(cfg(wildcards), wildcards.root, number))
    return out


def figure_model_text(wildcards, number):
    """params.model of plot_figNN: the figure's model level and why (read when the job is
    scheduled, after the checkpoint; a dry run before it says so)."""
    return study_hier.choice_text(model_choice_path(wildcards.root), number)


def figure_note_text(wildcards, number):
    """params.note of plot_figNN: the assumptions and the figure's model level."""
    return " ".join((pipeline.figure_note(cfg(wildcards), variant(wildcards), number),
                     figure_model_text(wildcards, number)))


def figure_assumptions(wildcards, number):
    """params.assumptions of plot_figNN: the assumptions paragraph of its report caption."""
    return pipeline.caption_assumptions(cfg(wildcards), variant(wildcards), number)


# ---- params of the model-study rules (studies_model.smk)
from shockbed.scene import Scene as SceneClass


def model_spec(func, *keys):
    """params.spec: canonical JSON of func(config of the job's root, *wildcard values)."""
    return lambda wildcards: json.dumps(
        func(cfg(wildcards), *(getattr(wildcards, k) for k in keys)), sort_keys=True)


def _study_note(wildcards, section):
    """The figure note of a model study, with the study's own grid."""
    c = runs.merge(cfg(wildcards), {"scene": {"numerics": {
        "cells_per_mm": cfg(wildcards)[section]["cells_per_mm"]}}})
    return f"Model study (not a figure of the paper). {pipeline.figure_note(c, variant(wildcards))}"


def model_combine_spec(wildcards):
    return json.dumps({"cfg": study_hier.choice_spec(cfg(wildcards)),
                       "note": _study_note(wildcards, "model_studies")}, sort_keys=True)


def model_note_spec(wildcards, section):
    return json.dumps({"note": _study_note(wildcards, section)}, sort_keys=True)


def level_scene_json(wildcards):
    """params.scene of rule simulate_level."""
    return runs.scene_json(study_hier.level_scene(
        cfg(wildcards), wildcards.material, int(wildcards.depth), wildcards.level))


def level_field_json(wildcards):
    """params.scene of rule simulate_field_level (the field scene at a model level)."""
    return runs.scene_json(runs.field_scene(
        cfg(wildcards), wildcards.material, int(wildcards.depth),
        study_hier.level_overrides(cfg(wildcards), wildcards.level)))


def level_sweep_json(wildcards):
    """params.scene of rule simulate_sweep_level."""
    base = runs.sweep_scene(cfg(wildcards), int(wildcards.index))
    over = study_hier.all_levels(cfg(wildcards))[wildcards.level]
    return runs.scene_json(SceneClass.from_dict(base).with_overrides(over).to_dict())


# ---- one's own experiment (issue 12, rules in experiment.smk): the file of
# --config experiment=PATH and every trace file it names are checked here, at parse time,
# so a bad file fails with one line before any job runs (shockbed.experiment.load).
from shockbed import experiment as exp_mod

EXPERIMENT = None
if config.get("experiment"):
    try:
        EXPERIMENT = exp_mod.load(config["experiment"])
    except ValueError as err:
        raise WorkflowError(str(err))

EXPERIMENT_CODE = [_rel(str(PKG / n)) for n in ("experiment.py", "traces.py")] + METRICS_PKG + \
    [_rel(str(PKG / "figures" / "experiment.py"))]


def _experiment():
    if EXPERIMENT is None:
        raise WorkflowError("target experiment needs an experiment file: "
                            "snakemake -j2 experiment --config experiment=PATH "
                            "(e.g. config/experiments/glass_nitrogen.yaml)")
    return EXPERIMENT


def experiment_outputs(wildcards=None):
    """The report files of the configured experiment."""
    out = _experiment().outputs()
    return [out["scores"], out["metrics"], *out["figures"]]
