# Included first: config validation, the two output roots, code inputs, input functions.
import os
from functools import partial
from pathlib import Path

from snakemake.utils import validate

try:
    import shockbed
    from shockbed import pipeline
except ImportError as err:  # the rules' scripts import it too
    raise WorkflowError(
        "the shockbed package is not importable: run `pip install -e .` in the repository "
        f"(in the environment that runs snakemake) first ({err})"
    )


validate(config, "../schemas/config.schema.yaml")

# One config per output root: production as written, smoke with `smoke:` merged over it.
# Both are validated and every scene is built here, so a bad value fails before any job.
CONFIGS = {}
for _root, _variant in pipeline.VARIANTS.items():
    CONFIGS[_root] = pipeline.variant_config(config, _variant)
    validate(CONFIGS[_root], "../schemas/config.schema.yaml")
    try:
        pipeline.check_config(CONFIGS[_root])
    except ValueError as err:
        raise WorkflowError(f"config ({_variant} variant): {err}")


wildcard_constraints:
    root="|".join(pipeline.VARIANTS),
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
# modules and on pipeline.py, which calls them.
PKG = Path(shockbed.__file__).resolve().parent
_POST = {"metrics.py", "claims.py", "pipeline.py", "cli.py", "bench.py"}
SIM_CODE = sorted(_rel(str(p)) for p in PKG.rglob("*.py")
                  if "figures" not in p.relative_to(PKG).parts and p.name not in _POST)
_PIPELINE = _rel(str(PKG / "pipeline.py"))
METRICS_CODE = [_rel(str(PKG / "metrics.py")), _PIPELINE]
CLAIMS_CODE = [_rel(str(PKG / "claims.py")), _PIPELINE]
FIGURE_CODE = sorted(_rel(str(p)) for p in (PKG / "figures").glob("*.py")) + METRICS_CODE
TABLE1 = _rel(str(pipeline.table1_path()))
DIGITISED_DIR = "data/digitised"
DIGITISED = sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.csv")) + \
    sorted(str(p) for p in Path(DIGITISED_DIR).glob("*.json"))


def cfg(wildcards):
    """The variant config of a job's output root."""
    return CONFIGS[wildcards.root]


def variant(wildcards):
    return pipeline.VARIANTS[wildcards.root]


# ---- params and input functions of the rules (wildcards -> values); the rule files
# hold rules only. Scenes are passed as canonical JSON so that params-based rerun
# detection sees every change of a run's scene and nothing else.
def scene_run(wildcards):
    """params.scene of rule simulate."""
    return pipeline.scene_json(
        pipeline.scene_for(cfg(wildcards), wildcards.material, int(wildcards.depth)))


def scene_sweep(wildcards):
    """params.scene of rule simulate_sweep."""
    return pipeline.scene_json(pipeline.sweep_scene(cfg(wildcards), int(wildcards.index)))


def scene_field(wildcards):
    """params.scene of rule simulate_field."""
    return pipeline.scene_json(
        pipeline.field_scene(cfg(wildcards), wildcards.material, int(wildcards.depth)))


def scene_porosity(wildcards):
    """params.scene of rule simulate_porosity."""
    return pipeline.scene_json(pipeline.porosity_scene(
        cfg(wildcards), wildcards.material, wildcards.tag, int(wildcards.depth)))


_RUN_LISTS = {
    "runs": pipeline.run_targets,
    "sweep": pipeline.sweep_targets,
    "porosity": pipeline.porosity_targets,
}


def metrics_inputs(wildcards):
    """Inputs of the metrics rule (the run files of one study and the metrics code)."""
    return {"runs": _RUN_LISTS[wildcards.study](cfg(wildcards), wildcards.root),
            "code": METRICS_CODE}


def figure_job_inputs(wildcards, number):
    """Inputs of the plot_figNN rules (runs that figure reads, code, digitised points)."""
    return {**pipeline.figure_inputs(cfg(wildcards), wildcards.root, number),
            "code": FIGURE_CODE, "digitised": DIGITISED}
