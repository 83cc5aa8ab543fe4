"""The deformable level inside the workflow: which jobs build deformable runs,
what each figure reads, the deformable metrics table and the figure notes.

The model level of every figure comes from the checkpoint ``model_choice``: a dry run
from scratch stops at it. :func:`dry_run_after_choice` shows the DAG behind it: a
temporary working directory holds the hierarchy study's outputs (placeholders) and a
model-choice table in which every figure is full, and the repository's Snakefile runs
there with ``-n``.
"""

from __future__ import annotations

import copy
import re
from pathlib import Path

import pandas as pd
import pytest
import yaml

from shockbed import pipeline, runs
from shockbed.studies import hierarchy as h

from helpers.workflow import CONFIG, REPO, job_counts, snakemake

# These tests run Snakemake in the repository (its lock, results/smoke/): under pytest-xdist
# one worker runs them, one after another (--dist loadgroup).
pytestmark = pytest.mark.xdist_group("snakemake_in_repo")

DEFORMABLE_JOB = re.compile(r"(runs|field)_deformable/|metrics/deformable\.csv")


@pytest.fixture(scope="module")
def cfg() -> dict:
    return runs.variant_config(yaml.safe_load(CONFIG.read_text()))


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    """A working directory whose model choice is done: every figure at the full model."""
    root = tmp_path_factory.mktemp("dag")
    res = root / "results"
    (res / "studies" / "hierarchy").mkdir(parents=True)
    (res / "figures").mkdir()
    for m in runs.ALL_MATERIALS:
        (res / "studies" / "hierarchy" / f"{m}.csv").write_text("placeholder\n")
        (res / "studies" / "hierarchy" / f"{m}_full.nc").write_text("placeholder\n")
    pd.DataFrame({"figure": list(runs.FIGURE_NUMBERS), "level": "full",
                  "reason": "test"}).to_csv(res / "studies" / "model_choice.csv", index=False)
    return root


def dry_run_after_choice(workdir: Path, target: str) -> list[dict]:
    """The jobs of ``snakemake -n target`` behind the model choice: [{rule, text}]."""
    rc, out = snakemake(target, "-n", "-s", str(REPO / "Snakefile"), "-d", str(workdir),
                        "--configfile", str(CONFIG))
    assert rc == 0, out[-3000:]
    assert "model_hierarchy_material" not in job_counts(out), "the placeholder choice reran"
    jobs = []
    for block in re.split(r"\n(?=\[[A-Z][a-z]{2} )", out):   # one block a job, from its date
        m = re.search(r"^(?:local)?(?:rule|checkpoint) (\w+):", block, re.M)
        if m:
            jobs.append({"rule": m.group(1), "text": block})
    return jobs


@pytest.fixture(scope="module")
def all_jobs(workdir) -> list[dict]:
    """The jobs of ``all`` behind the model choice (one dry run for the tests that read it)."""
    return dry_run_after_choice(workdir, "all")


def outputs(jobs, rule):
    return sorted(re.search(r"output: (\S+)", j["text"]).group(1).rstrip(",")
                  for j in jobs if j["rule"] == rule)


# ------------------------------------------------------------------ the DAG
def test_figure_4_schedules_no_deformable_job(workdir):
    jobs = dry_run_after_choice(workdir, "fig04")
    assert {j["rule"] for j in jobs} >= {"simulate", "plot_fig04"}
    assert not [j["rule"] for j in jobs if DEFORMABLE_JOB.search(j["text"])]


def test_figure_5_schedules_the_deformable_runs_of_its_cases(workdir):
    jobs = dry_run_after_choice(workdir, "fig05")
    assert outputs(jobs, "simulate_level") == ["results/runs_deformable/N2_L138.nc",
                                               "results/runs_deformable/N4_L138.nc"]
    plot = [j for j in jobs if j["rule"] == "plot_fig05"][0]["text"]
    assert "results/runs_deformable/N2_L138.nc" in plot


def test_all_builds_deformable_runs_only_for_figures_5_13_their_table_and_the_claims(
        all_jobs, cfg):
    jobs = all_jobs
    assert outputs(jobs, "simulate_level") == sorted(runs.deformable_targets(cfg, "results"))
    assert outputs(jobs, "simulate_field_level") == sorted(
        runs.field_deformable_targets(cfg, "results"))
    readers = {j["rule"] for j in jobs if DEFORMABLE_JOB.search(j["text"])}
    # model_hierarchy_beyond: the deformable rows of the hierarchy table, from these runs
    allowed = {"simulate_level", "simulate_field_level", "metrics", "claims", "all",
               "model_hierarchy_beyond"} | {f"plot_fig{n:02d}" for n in range(5, 14)}
    assert readers <= allowed and {"plot_fig05", "plot_fig06", "plot_fig13", "claims"} <= readers
    claims = [j for j in jobs if j["rule"] == "claims"][0]["text"]
    assert "results/metrics/deformable.csv" in claims
    # the claims read the deformable table, not the deformable run files
    assert "runs_deformable/" not in re.search(r"input: (.*)", claims).group(1)


def test_the_hierarchy_reads_the_deformable_runs_and_the_model_choice_does_not(all_jobs, cfg):
    jobs = all_jobs
    beyond = [j for j in jobs if j["rule"] == "model_hierarchy_beyond"]
    assert len(beyond) == len(cfg["model_studies"]["materials"])
    n2 = [j["text"] for j in beyond if "hierarchy/N2_deformable.csv" in j["text"]][0]
    assert "results/runs_deformable/N2_L138.nc" in n2 and "hierarchy/N2_full.nc" in n2
    report = [j["text"] for j in jobs if j["rule"] == "model_hierarchy_report"][0]
    assert "results/studies/model_beyond.csv" in report
    # from scratch, the checkpoint waits for the study jobs and nothing else
    rc, out = snakemake("-n", "--forceall", "results/studies/model_choice.csv")
    assert rc == 0, out[-3000:]
    assert set(job_counts(out)) == {"model_hierarchy_material", "model_choice", "total"}


# ------------------------------------------------------------------ inputs and scenes
def test_figure_inputs_name_the_deformable_runs_of_the_same_cases(cfg):
    for n in runs.FIGURE_NUMBERS:
        inputs = runs.figure_inputs(cfg, "results", n)
        if n in (2, 3, 4):
            assert not {"deformable", "field_deformable"} & set(inputs), n
        elif n == 6:
            assert inputs["field_deformable"] == [p.replace("/field/", "/field_deformable/")
                                                  for p in inputs["field"]]
        else:
            assert inputs["deformable"] == [runs.at_level(p, "deformable") for p in inputs["runs"]]
        # a figure at another model level moves its runs, never its deformable runs
        moved = runs.figure_inputs(cfg, "results", n, "filtration")
        for key in ("deformable", "field_deformable", "field"):
            assert moved.get(key) == inputs.get(key)
        assert all("/runs_filtration/" in p for p in moved["runs"]) if "runs" in moved else True


def test_field_deformable_scene_keeps_the_field_output(cfg):
    scene = runs.field_scene(cfg, "N4", 138, runs.deformable_overrides(cfg))
    rigid = runs.field_scene(cfg, "N4", 138)
    assert scene["model"]["skeleton"] == "deformable" and rigid["model"]["skeleton"] == "rigid"
    assert scene["output"] == rigid["output"] and scene["output"]["field"] is True
    assert scene["output"]["field_dt_us"] == cfg["field_runs"]["output"]["field_dt_us"]


def test_smoke_builds_the_same_deformable_runs_on_its_grid(cfg):
    smoke = runs.variant_config(yaml.safe_load(CONFIG.read_text()), "smoke")
    assert len(runs.deformable_targets(smoke, "results/smoke")) == \
        len(smoke["materials"]) * len(smoke["depths_mm"])
    scene = h.level_scene(smoke, "N2", 138, "deformable")
    assert scene["model"]["skeleton"] == "deformable"
    assert scene["numerics"]["cells_per_mm"] == smoke["scene"]["numerics"]["cells_per_mm"]
    assert "results/smoke/metrics/deformable.csv" in runs.all_targets(smoke, "results/smoke")


def test_a_config_without_the_deformable_level_is_refused(cfg):
    bad = copy.deepcopy(cfg)
    bad["model_studies"]["beyond"] = {}
    with pytest.raises(ValueError, match="model_studies.beyond.deformable"):
        runs.check_config(bad)


# ------------------------------------------------------------------ tables and notes
def _tiny_runs(tmp_path, cfg):
    """A rigid and a deformable run of N4 at 37 mm on a coarse, short scene."""
    small = runs.merge(cfg, {"scene": {"numerics": {"cells_per_mm": 1.0},
                                       "output": {"t_end_ms": 2.0, "sample_us": 10.0},
                                       "geometry": {"column_mm": 300.0}}})
    rigid = tmp_path / "results" / "runs" / "N4_L037.nc"
    deform = Path(runs.at_level(str(rigid), "deformable"))
    pipeline.run_one(runs.scene_for(small, "N4", 37), rigid)
    pipeline.run_one(h.level_scene(small, "N4", 37, "deformable"), deform)
    return rigid, deform


def test_the_deformable_table_is_not_blanked_and_reaches_the_claims(tmp_path, cfg, monkeypatch):
    rigid, deform = _tiny_runs(tmp_path, cfg)
    choice = tmp_path / "results" / "studies" / "model_choice.csv"
    choice.parent.mkdir(parents=True)
    pd.DataFrame({"figure": list(runs.FIGURE_NUMBERS), "level": "full",
                  "reason": "t"}).to_csv(choice, index=False)
    metrics = tmp_path / "results" / "metrics"
    out = pipeline.metrics_csv([deform], metrics / "deformable.csv", study="deformable")
    table = pd.read_csv(out)
    assert list(table["study"]) == ["deformable"] and list(table["level"]) == ["deformable"]
    assert table[["C_R", "C_E", "slope_Pa_s", "T5_max_Pa"]].notna().all(axis=None)
    # the same run in a table of the hierarchy's levels is blanked (no figure chose it)
    blanked = pd.read_csv(pipeline.metrics_csv([deform], metrics / "other.csv"))
    assert blanked[["C_R", "slope_Pa_s"]].isna().all(axis=None)

    pipeline.metrics_csv([rigid], metrics / "runs.csv")
    seen = {}

    def evaluate(runs_table, **kw):
        seen["runs"] = runs_table
        return []

    monkeypatch.setattr(pipeline, "evaluate_claims", evaluate)
    monkeypatch.setattr(pipeline, "write_ledger", lambda rows, a, b: None)
    pipeline.claims_ledger([metrics / "runs.csv", metrics / "deformable.csv"], [],
                           runs.table1_path(), tmp_path, tmp_path / "c.csv", tmp_path / "c.md")
    assert sorted(seen["runs"]["study"]) == ["deformable", "production"]


def test_notes_name_the_assumed_stiffness_on_figures_5_13_only(cfg):
    base_note, base_caption = pipeline.figure_note(cfg), pipeline.caption_assumptions(cfg)
    for n in runs.FIGURE_NUMBERS:
        note = pipeline.figure_note(cfg, number=n)
        caption = pipeline.caption_assumptions(cfg, number=n)
        if n in (2, 3, 4):
            assert (note, caption) == (base_note, base_caption)
        else:
            for text in (note, caption):
                assert "Beyond the paper: deformable skeleton" in text
                assert "c_s = 200 m/s" in text and "docs/deformable.md" in text
    faster = runs.merge(cfg, {"scene": {"model": {"skeleton_wave_speed": 400.0}}})
    assert "c_s = 400 m/s" in pipeline.figure_note(faster, number=7)
