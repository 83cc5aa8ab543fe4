"""Tests of the Snakemake workflow, of shockbed.pipeline (the functions its jobs call) and of
shockbed.runs (the scenes and files of a config).

The fast tests check the config and its schema, the scenes and file lists the workflow
derives from it, dry runs (``all``, ``smoke``, one figure) and the linter. The slow test
runs the ``smoke`` target for real: it writes only under ``results/smoke/`` (git-ignored),
never into the production ``results/`` tree.
"""

from __future__ import annotations

import copy
import re
import time
from pathlib import Path

import pandas as pd
import pytest
import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from shockbed import pipeline, runs
from shockbed.claims import CLAIMS
from shockbed.materials import carman_kozeny_f, get_material
from shockbed.studies import hierarchy

from helpers.workflow import CONFIG, REPO, job_counts, snakemake

# These tests run Snakemake in the repository (its lock, results/smoke/): under pytest-xdist
# one worker runs them, one after another (--dist loadgroup).
pytestmark = pytest.mark.xdist_group("snakemake_in_repo")

SCHEMA = REPO / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture(scope="module")
def config() -> dict:
    return yaml.safe_load(CONFIG.read_text())


# ------------------------------------------------------------------ schema
def test_schema_accepts_the_config(config):
    validate(copy.deepcopy(config), str(SCHEMA))


@pytest.mark.parametrize("path, value, key", [
    (("scene", "numerics", "cells_per_mm"), 0.0, "cells_per_mm"),
    (("depths_mm",), [22, 37.5], "37.5"),
    (("permeability_sweep", "material"), "N9", "N9"),
    (("smoke", "scene", "output", "t_end_ms"), -1, "t_end_ms"),
])
def test_schema_rejects_a_bad_value_naming_the_key(config, path, value, key):
    bad = copy.deepcopy(config)
    node = bad
    for k in path[:-1]:
        node = node.setdefault(k, {})
    node[path[-1]] = value
    with pytest.raises(WorkflowError, match=key):
        validate(bad, str(SCHEMA))


def test_schema_rejects_an_unknown_key(config):
    bad = copy.deepcopy(config)
    bad["scene"]["numerics"]["cell_per_mm"] = 2
    with pytest.raises(WorkflowError, match="cell_per_mm"):
        validate(bad, str(SCHEMA))


def test_bad_config_fails_before_any_job(tmp_path):
    override = tmp_path / "bad.yaml"
    override.write_text("scene:\n  numerics:\n    limiter: nonsense\n")
    rc, out = snakemake("-n", "all", "--configfile", str(CONFIG), str(override))
    assert rc != 0
    # named either by the schema (instance path) or by the scene validation
    assert ("numerics.limiter" in out or "['numerics']['limiter']" in out) and "nonsense" in out
    assert "Job stats" not in out


# ------------------------------------------------------------------ pipeline functions
def test_smoke_variant_merges_over_production(config):
    prod = runs.variant_config(config, "production")
    smoke = runs.variant_config(config, "smoke")
    assert "smoke" not in prod and "smoke" not in smoke
    assert smoke["scene"]["numerics"]["cells_per_mm"] == config["smoke"]["scene"]["numerics"]["cells_per_mm"]
    assert smoke["scene"]["numerics"]["flux"] == prod["scene"]["numerics"]["flux"]  # kept
    assert smoke["depths_mm"] == config["smoke"]["depths_mm"]
    assert prod["depths_mm"] == config["depths_mm"]


def test_smoke_never_writes_into_production(config):
    prod = set(runs.all_targets(runs.variant_config(config), "results"))
    smoke = runs.all_targets(runs.variant_config(config, "smoke"), "results/smoke")
    assert all(p.startswith("results/smoke/") for p in smoke)
    assert not prod & set(smoke)


def test_scene_for_is_the_config_scene_with_the_layer(config):
    cfg = runs.variant_config(config)
    sc = runs.scene_for(cfg, "N3", 37)
    assert sc["layer"]["material"] == "N3" and sc["layer"]["depth_mm"] == 37.0
    assert sc["probes"]["G_mm"] == cfg["scene"]["probes"]["G_mm"]
    assert sc["numerics"] == {**sc["numerics"], **cfg["scene"]["numerics"]}
    assert runs.scene_json(sc) == runs.scene_json(copy.deepcopy(sc))


def test_permeability_sweep_spans_the_requested_range(config):
    cfg = runs.variant_config(config)
    sw = cfg["permeability_sweep"]
    scenes = runs.sweep_scenes(cfg)
    assert len(scenes) == sw["points"] >= 10
    eps = get_material(sw["material"]).eps
    f = [carman_kozeny_f(s["layer"]["d_mm"], eps) for s in scenes]
    assert f[0] == pytest.approx(sw["f_min_mm2"]) and f[-1] == pytest.approx(sw["f_max_mm2"])
    assert sw["f_min_mm2"] <= 1e-4 and sw["f_max_mm2"] >= 2e-2
    ratios = [b / a for a, b in zip(f, f[1:])]
    assert ratios == pytest.approx([ratios[0]] * len(ratios))  # log spaced
    assert all(s["layer"]["depth_mm"] == sw["depth_mm"] for s in scenes)


def test_field_and_porosity_scenes(config):
    cfg = runs.variant_config(config)
    assert runs.field_scene(cfg, "N2")["output"]["field"] is True
    scenes = runs.porosity_scenes(cfg)
    assert ("N2", "m10") in scenes and ("N2", "p10") in scenes and len(scenes) == 4
    eps = get_material("N2").eps
    assert scenes[("N2", "m10")]["layer"]["eps"] == pytest.approx(0.9 * eps)
    assert scenes[("N2", "p10")]["model"] == runs.scene_for(cfg, "N2", 37)["model"]
    assert runs.porosity_tag(-0.1) == "m10" and runs.porosity_tag(0.05) == "p05"


def test_check_config_names_what_is_missing(config):
    cfg = runs.variant_config(config)
    cfg["depths_mm"] = [22, 37, 84]
    with pytest.raises(ValueError, match="depths_mm.*138"):
        runs.check_config(cfg)
    cfg = runs.variant_config(config)
    cfg["scene"]["probes"]["G_mm"] = 100.0  # below the deepest layer
    with pytest.raises(ValueError, match="probes.G_mm"):
        runs.check_config(cfg)


def test_figures_request_only_what_they_show(config):
    cfg = runs.variant_config(config)
    fig07 = runs.figure_inputs(cfg, "results", 7)["runs"]
    assert {Path(p).name[:2] for p in fig07} == {"N1", "N2", "N3"}
    assert len(fig07) == 3 * len(cfg["depths_mm"])
    fig10 = runs.figure_inputs(cfg, "results", 10)
    # figures 5-13 also read the deformable runs of their cases, drawn beside the rigid ones
    assert set(fig10) == {"runs", "deformable"} and all("/N2_L" in p for p in fig10["runs"])
    assert set(runs.figure_inputs(cfg, "results", 6)) == {"field", "field_deformable"}
    assert "sweep" in runs.figure_inputs(cfg, "results", 3)
    with pytest.raises(ValueError):
        runs.figure_inputs(cfg, "results", 14)


def test_notes_state_the_assumptions(config):
    cfg = runs.variant_config(config)
    note = pipeline.figure_note(cfg)
    for text in ("G = 160", "T1 = 98", "T2 = 58", "T3 = 18", "p1 = 1.0e5 Pa", "293 K", "heat capac"):
        assert text in note
    assert "SMOKE" in pipeline.figure_note(runs.variant_config(config, "smoke"), "smoke")
    assert "rigid" in pipeline.caption_assumptions(cfg)


def test_study_notes_state_the_study_grid_and_the_compaction_note_the_deformable_level(config):
    cfg = runs.variant_config(config)
    grid = runs.merge(cfg, {"scene": {"numerics": {
        "cells_per_mm": cfg["model_studies"]["cells_per_mm"]}}})
    note = pipeline.study_note(cfg, "production", "model_studies")
    assert note == f"Model study (not a figure of the paper). {pipeline.figure_note(grid)}"
    assert "Computed (shockbed, rigid layer, no fitted parameters)" in note
    # every panel of the compaction figure draws the deformable level: its note says so
    comp = pipeline.compaction_note(cfg, "production")
    assert comp.startswith("Model study (not a figure of the paper). Computed (shockbed, "
                           "deformable-skeleton level, no fitted parameters), Ms = 1.3, ")
    assert "rigid layer" not in comp and comp.endswith(pipeline.NOTE_SKELETON)
    cpm = cfg["compaction_study"]["cells_per_mm"]
    assert f"{cpm:g} cell{'' if cpm == 1 else 's'}/mm" in comp
    smoke = pipeline.compaction_note(runs.variant_config(config, "smoke"), "smoke")
    assert "SMOKE TEST" in smoke and "deformable-skeleton level" in smoke


def test_check_variant_names_the_variant_and_the_part(config):
    pipeline.check_variant(runs.variant_config(config, "smoke"), "smoke")
    cfg = runs.variant_config(config)
    cfg["shock_tube"]["threshold"] = 0.5
    with pytest.raises(ValueError, match=r"^config \(production variant\), model studies: "):
        pipeline.check_variant(cfg)
    cfg = runs.variant_config(config)
    cfg["depths_mm"] = [22, 37, 84]
    with pytest.raises(ValueError, match=r"^config \(smoke variant\): depths_mm.*138"):
        pipeline.check_variant(cfg, "smoke")


def test_timing_sums_the_benchmark_files_by_rule(tmp_path):
    head = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    files = {"simulate/N1_L010.tsv": (10.5, 300.0, 10.0),
             "simulate/N2_L022.tsv": (4.5, 200.0, 4.0),
             "simulate_level/deformable/N1_L010.tsv": (30.0, 500.0, 29.0),
             "claims.tsv": (2.0, "NA", 1.5)}
    bench = tmp_path / "benchmarks"
    for rel, (sec, rss, cpu) in files.items():
        (bench / rel).parent.mkdir(parents=True, exist_ok=True)
        (bench / rel).write_text(head + f"{sec}\t0:00:10\t{rss}\t1\t1\t1\t0\t0\t90\t{cpu}\n")
    table = pd.read_csv(pipeline.timing_csv(bench, tmp_path / "benchmarks.csv"))
    assert list(table["rule"]) == ["simulate_level", "simulate", "claims"]
    assert list(table["jobs"]) == [1, 2, 1]
    assert list(table["s"]) == [30.0, 15.0, 2.0]
    # threaded jobs: Snakemake's cpu_time and max_rss are the whole process's, not summed
    assert list(table.columns) == ["rule", "jobs", "s"]


def test_run_metrics_and_figure_functions(tmp_path, config):
    """The jobs' functions on two tiny runs (coarse grid, short column and time)."""
    cfg = runs.variant_config(config, "smoke")
    cfg["scene"]["output"]["t_end_ms"] = 2.0
    cfg["scene"]["geometry"]["column_mm"] = 300.0
    files = []
    for depth in (30, 60):
        out = tmp_path / "runs" / f"N1_L{depth:03d}.nc"
        pipeline.run_one(runs.scene_json(runs.scene_for(cfg, "N1", depth)), out)
        files.append(out)
    table = pipeline.metrics_csv(files, tmp_path / "metrics" / "runs.csv")
    rows = pipeline.read_tables([table])
    assert list(rows["study"]) == ["production", "production"]
    assert list(rows["depth_mm"]) == [30.0, 60.0]
    png, pdf = pipeline.make_figure(9, {"runs": files}, tmp_path / "figures" / "fig09.png",
                                    note=pipeline.figure_note(cfg, "smoke"),
                                    digitised_dir=tmp_path / "no_digitised")
    assert png.stat().st_size > 0 and pdf.stat().st_size > 0


def test_digitised_files_reach_only_their_figure(tmp_path):
    """A digitised curve (test fixture, not data) becomes an overlay frame of its figure."""
    (tmp_path / "fig09b_N1_measured.csv").write_text(
        "# figure: 9\n# panel: b\n# series: measured\n# material: N1\n# depth_mm:\n"
        "# x_units: mm\n# y_units: bar/ms\nx,y\n30,0.5\n60,0.3\n")
    frames = pipeline.digitised_frames(tmp_path, 9)
    assert len(frames) == 1 and list(frames[0]["x"]) == [30.0, 60.0]
    assert frames[0].attrs["x_unit"] == "mm" and frames[0].attrs["panel"] == "b"
    assert "depth_mm" not in frames[0].attrs  # empty header values are dropped
    assert pipeline.digitised_frames(tmp_path, 10) == []


# ------------------------------------------------------------------ snakemake
# The model level of every figure's runs comes from the checkpoint model_choice:
# a dry run from scratch (--forceall) shows the model-hierarchy study and the checkpoint;
# the simulations behind it appear once the checkpoint has run. What they will be is
# checked through the same functions the input functions call (all full: the choice of a
# study where no cheaper level meets its tolerance).
def _full_choice():
    return {n: "full" for n in runs.FIGURE_NUMBERS}


def test_dry_run_all(config):
    rc, out = snakemake("-n", "--forceall", "all")
    assert rc == 0, out
    jobs = job_counts(out)
    assert jobs["model_hierarchy_material"] == 5 and jobs["model_choice"] == 1
    assert all(jobs.get(f"plot_fig{n:02d}") == 1 for n in runs.FIGURE_NUMBERS)
    assert "results/smoke/" not in out
    sets = hierarchy.run_sets(runs.variant_config(config), "results", _full_choice())
    assert len(set(sets["runs"])) == 55 and all(p.startswith("results/runs/") for p in sets["runs"])


def test_dry_run_smoke(config):
    rc, out = snakemake("-n", "--forceall", "smoke")
    assert rc == 0, out
    jobs = job_counts(out)
    assert jobs["model_choice"] == 1 and jobs["claims"] == 1
    assert all(jobs.get(f"plot_fig{n:02d}") == 1 for n in runs.FIGURE_NUMBERS)
    assert " results/runs/" not in out
    sets = hierarchy.run_sets(runs.variant_config(config, "smoke"), "results/smoke",
                              _full_choice())
    assert len(set(sets["runs"])) == 20


def test_one_figure_builds_only_its_inputs(config):
    rc, out = snakemake("-n", "--forceall", "fig07")
    assert rc == 0, out
    jobs = job_counts(out)
    assert set(jobs) == {"model_hierarchy_material", "model_choice", "plot_fig07", "fig07",
                         "total"}
    sets = hierarchy.run_sets(runs.variant_config(config), "results", _full_choice())
    assert len(sets["figures"][7]["runs"]) == 33
    for other in ("N4_L", "N5_L", "/sweep/", "results/metrics/"):
        assert other not in out


def test_code_inputs_are_what_each_step_runs():
    """From the import graph: a simulation reads the kernels the models import and no
    figure, claim or study; a study's computing job reads its study but no figure or claim."""
    rc, out = snakemake("-n", "--forceall", "results/runs/N2_L037.nc",
                        "results/studies/hierarchy/N2.csv")
    assert rc == 0, out
    inputs = {m.group(1): m.group(2).split(", ")
              for m in re.finditer(r"^rule (\w+):\n    input: (.*)$", out, re.M)}
    for rule in ("simulate", "model_hierarchy_material"):
        code = inputs[rule]
        assert {"src/shockbed/models/euler/solver.py", "src/shockbed/numerics/stepper.py",
                "src/shockbed/scene.py", "src/shockbed/io.py"} <= set(code), code
        assert not [p for p in code if p.startswith(("src/shockbed/figures/",
                                                     "src/shockbed/claims"))], code
    assert "src/shockbed/studies/hierarchy.py" in inputs["model_hierarchy_material"]
    assert not [p for p in inputs["simulate"] if "/studies/" in p or p.endswith("pipeline.py")]
    assert "benchmark: results/benchmarks/simulate/N2_L037.tsv" in out


def test_lint_is_clean():
    rc, out = snakemake("--lint")
    assert rc == 0, out
    assert "Lints for rule" not in out and "Lints for snakefile" not in out, out


@pytest.mark.slow
def test_smoke_runs_end_to_end(tmp_path):
    """``snakemake -j2 smoke`` for real (incremental: reruns only what is out of date).

    From scratch it takes about a minute on two cores (numba compilation included).
    Then: a second invocation has nothing to do, and a config change reruns exactly
    the runs it alters and what depends on them.
    """
    start = time.monotonic()
    rc, out = snakemake("-j2", "smoke", timeout=900)
    elapsed = time.monotonic() - start
    assert rc == 0, out[-5000:]
    root = REPO / "results" / "smoke"
    for n in runs.FIGURE_NUMBERS:
        for ext in ("png", "pdf"):
            assert (root / "figures" / f"fig{n:02d}.{ext}").stat().st_size > 0
    ledger = (root / "claims.csv").read_text().splitlines()
    # one row a claim, S2 under its two readings and its tendency (S2, S2a, S2t) included,
    # and the deformable level's C1-C7
    assert len(ledger) == 1 + len(CLAIMS) == 1 + 23 and ledger[0].startswith("id,")
    assert (root / "claims.md").is_file()
    # params are stable: a second invocation finds nothing to do
    rc, out = snakemake("-n", "smoke")
    assert rc == 0 and "Nothing to be done" in out, out
    print(f"smoke: {elapsed:.1f} s")

    override = tmp_path / "change.yaml"
    override.write_text("smoke:\n  permeability_sweep:\n    f_max_mm2: 0.03\n")
    rc, out = snakemake("-n", "smoke", "--configfile", str(CONFIG), str(override))
    assert rc == 0, out
    jobs = job_counts(out)
    # the sweep's first point (f_min) is unchanged; the others and their dependents rerun
    assert jobs == {"simulate_sweep": 2, "metrics": 1, "plot_fig03": 1, "claims": 1,
                    "smoke": 1, "total": 6}, out
