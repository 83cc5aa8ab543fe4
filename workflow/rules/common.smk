# Included first: config validation, the two output roots, code inputs, input functions.
import os
import re
from functools import partial
from pathlib import Path, PurePosixPath

from snakemake.utils import validate

try:
    from shockbed import codegraph, jobs, pipeline, runs
    from shockbed import experiment as exp_mod
    from shockbed.scene import Scene, canonical_json
    from shockbed.studies import compaction as study_comp
    from shockbed.studies import hierarchy as study_hier
    from shockbed.studies import shock_tube as study_tube
    from shockbed.studies import stability as study_stability
    from shockbed.studies import uncertainty as study_unc
    from shockbed.studies import work_precision as study_wp
except ImportError as err:  # the rules' run: blocks call it
    raise WorkflowError(
        "the shockbed package is not importable: run `pip install -e .` in the repository "
        f"(in the environment that runs snakemake) first ({err})"
    )


validate(config, "../schemas/config.schema.yaml")

# One config per output root: production as written, smoke with `smoke:` merged over it.
# Both are validated and every scene (of the figures and of every study) is built here,
# so a bad value fails before any job. Production is the config validated above (less
# `smoke:`): validating it again would only read the schema again (0.3 s).
CONFIGS = {}
for _root, _variant in runs.VARIANTS.items():
    CONFIGS[_root] = runs.variant_config(config, _variant)
    if _variant != "production":
        validate(CONFIGS[_root], "../schemas/config.schema.yaml")
    try:
        pipeline.check_variant(CONFIGS[_root], _variant)
    except ValueError as err:
        raise WorkflowError(str(err))


wildcard_constraints:
    root="|".join(runs.VARIANTS),
    material="N[1-5]",
    depth=r"\d{3}",
    index=r"\d{2}",
    tag=r"[mp]\d{2}",
    level=r"[a-z][a-z0-9]*",


def _rel(path):
    """Path relative to the working directory when below it (keeps rules portable)."""
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


# ---- code inputs. Snakemake does not see edits of imported modules: the package code a
# step runs is an input of its rules, so that editing a module reruns exactly the steps
# that run it. Each list is read from the import graph (shockbed.codegraph, lazy imports
# included): the modules the step calls and all they import, so that a new module, or a
# module turned into a package, counts wherever it is imported, with no list to edit. A
# package named as a root stands for all its modules; `skip` names what the walk does
# not enter, the parts of a module that only another step runs.
PKG_FILES = codegraph.module_files()
IMPORTS = codegraph.import_graph(PKG_FILES)


def code(*roots, skip=()):
    """The files of the modules that run when ``roots`` are imported (less ``skip``)."""
    return [_rel(str(p)) for p in codegraph.code_files(roots, skip, PKG_FILES, IMPORTS)]


# The simulations: what pipeline.run_one calls (the scene, the model levels and their
# kernels, the netCDF writer). pipeline itself, which dispatches every step, is no root:
# its imports serve the other steps; it is an input of the post-processing, as one file.
SIM_CODE = code("shockbed.simulate", "shockbed.io")
PIPELINE = [_rel(str(PKG_FILES["shockbed.pipeline"]))]
# The metrics tables read run files: they never simulate and never draw.
_READS_RUNS = ("shockbed.simulate", "shockbed.figures")
METRICS_CODE = PIPELINE + code("shockbed.metrics", "shockbed.io", "shockbed.runs",
                               skip=_READS_RUNS)
# the runs and sweep tables blank what the model choice did not validate
MODEL_METRICS_CODE = PIPELINE + code("shockbed.metrics", "shockbed.io", "shockbed.runs",
                                     "shockbed.studies.hierarchy", skip=_READS_RUNS)
CLAIMS_CODE = PIPELINE + code("shockbed.claims", "shockbed.io", "shockbed.runs",
                              skip=_READS_RUNS)
# The figures: the figure modules, the metrics they plot, the digitised points (claims'
# loader), and the model choice and uncertainty bands their notes and bands come from.
FIGURE_CODE = PIPELINE + code("shockbed.figures", "shockbed.metrics", "shockbed.io",
                              "shockbed.claims", "shockbed.studies.hierarchy",
                              "shockbed.studies.uncertainty", skip=("shockbed.simulate",))


def study_code(study):
    """The code of a study's jobs that compute (shockbed.studies.<study>): all it runs but
    the claims and figures of its combine job."""
    return code(f"shockbed.studies.{study}", skip=("shockbed.claims", "shockbed.figures"))


def study_combine_code(study):
    """The code of a study's combine job: the study module and all it imports."""
    return code(f"shockbed.studies.{study}")


# the materials file the runs read: Table 1, or the config's scene.layer.materials_file
TABLE1 = (config["scene"].get("layer") or {}).get("materials_file") or _rel(str(runs.table1_path()))
DIGITISED_DIR = "data/digitised"
DIGITISED = sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.csv")) + \
    sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.json"))


def job_key(path):
    """The wildcards of a path as a file name (the benchmark of a job of a rule that runs
    many): runs_{level}/{material}_L{depth} -> {level}/{material}_L{depth}."""
    path = PurePosixPath(path)
    return str(PurePosixPath(*re.findall(r"\{\w+\}", path.parent.name), path.name))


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


# ---- model levels. The hierarchy study's checkpoint `model_choice` writes
# {root}/studies/model_choice.csv (one model level per figure, chosen from the study's
# numbers by shockbed.studies.hierarchy.choose); the figures, the metrics tables and the
# claims take their run files from it. Run files of a level other than the full model
# live under {root}/runs_{level}/, {root}/sweep_{level}/ and {root}/field_{level}/
# (rules simulate_*level in simulate.smk).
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
    if wildcards.table == "porosity":
        return {"runs": runs.porosity_targets(cfg(wildcards), wildcards.root),
                "code": METRICS_CODE}
    if wildcards.table == runs.DEFORMABLE:
        # the rigid runs of the same cases: the deformable T4's rate over their sections (C3)
        return {"runs": runs.deformable_targets(cfg(wildcards), wildcards.root),
                "references": runs.run_targets(cfg(wildcards), wildcards.root),
                "code": METRICS_CODE}
    sets, path = run_sets(wildcards)
    return {"runs": sets[wildcards.table], "choice": path, "code": MODEL_METRICS_CODE}


def claims_inputs(wildcards):
    """Inputs of the claims rule: metrics tables, the runs they came from, Table 1, the
    digitised points, the shock-tube windows of claims R2, R3, S2, and the code."""
    sets, path = run_sets(wildcards)
    root = wildcards.root
    return {"tables": [f"{root}/metrics/{s}.csv" for s in runs.METRICS_TABLES]
            + [study_tube.claims_path(root)],
            "runs": sets["runs"], "table1": TABLE1, "digitised": DIGITISED,
            "choice": path, "code": CLAIMS_CODE}


def figure_job_inputs(wildcards, number):
    """Inputs of the plot_figNN rules (runs that figure reads at its model level, the
    model choice, the uncertainty bands of figures 3, 5, 9-13, code, digitised points)."""
    sets, path = run_sets(wildcards)
    out = {**sets["figures"][number], "choice": path, "code": FIGURE_CODE,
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


# ---- params of the study rules (studies_*.smk): specs and notes as canonical JSON
def model_spec(func, *keys):
    """params.spec: canonical JSON of func(config of the job's root, *wildcard values)."""
    return lambda wildcards: canonical_json(
        func(cfg(wildcards), *(getattr(wildcards, k) for k in keys)))


def model_combine_spec(wildcards):
    return canonical_json({"cfg": study_hier.choice_spec(cfg(wildcards)),
                           "note": pipeline.study_note(cfg(wildcards), variant(wildcards),
                                                       "model_studies")})


def model_note_spec(wildcards, section):
    return canonical_json({"note": pipeline.study_note(cfg(wildcards), variant(wildcards),
                                                       section)})


def compaction_combine_spec(wildcards):
    """params.spec of compaction_combine: the default stiffness and the figure note."""
    return canonical_json({**study_comp.combine_spec(cfg(wildcards)),
                           "note": pipeline.compaction_note(cfg(wildcards), variant(wildcards))})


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
    return runs.scene_json(Scene.from_dict(base).with_overrides(over).to_dict())


# ---- one's own experiment (rules in experiment.smk): the file of
# --config experiment=PATH and every trace file it names are checked here, at parse time,
# so a bad file fails with one line before any job runs (shockbed.experiment.load).
EXPERIMENT = None
if config.get("experiment"):
    try:
        EXPERIMENT = exp_mod.load(config["experiment"])
    except ValueError as err:
        raise WorkflowError(str(err))

# the report reads run files: it never simulates (experiment_run does)
EXPERIMENT_CODE = code("shockbed.experiment", skip=("shockbed.simulate", "shockbed.pipeline"))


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
