# Simulations: one netCDF file per scene. The full scene goes through params (JSON), so a
# config change reruns exactly the runs it alters; the package code and Table 1 are inputs.
# The rules differ only in their files, their scene and their resources: one table, one
# rule a row. A path is below {root} and without extension: the run file is
# {root}/<path>.nc, its log {root}/logs/<path>.log, its benchmark
# {root}/benchmarks/<rule>/<the path's wildcards>.tsv.
from collections import namedtuple

Simulation = namedtuple("Simulation", "name doc path scene runtime mem_mb")

SIMULATIONS = (
    Simulation("simulate",
               "A Table 1 material at an integer depth in mm, e.g. results/runs/N2_L037.nc.",
               "runs/{material}_L{depth}", scene_run, 20, 1000),
    Simulation("simulate_sweep",
               "Permeability-sweep point {index}: a synthetic particle diameter (figure 3).",
               "sweep/f{index}", scene_sweep, 20, 1000),
    Simulation("simulate_field",
               "A run that also records the pressure field p(x, t) (figure 6).",
               "field/{material}_L{depth}", scene_field, 30, 2000),
    Simulation("simulate_porosity",
               "A Table 1 material with its porosity scaled by 1 -/+ the tag's percent "
               "(claim M1).",
               "porosity/{material}_L{depth}_eps{tag}", scene_porosity, 20, 1000),
    Simulation("simulate_level",
               "A production run at a model level other than the full model: a level a "
               "figure chose, or the deformable skeleton (every material and depth: "
               "figures 5, 7-13, the claims).",
               "runs_{level}/{material}_L{depth}", level_scene_json, 20, 1000),
    Simulation("simulate_field_level",
               "A field run (figure 6) at a model level: the deformable skeleton's field runs.",
               "field_{level}/{material}_L{depth}", level_field_json, 30, 2000),
    Simulation("simulate_sweep_level",
               "A permeability-sweep point at a model level other than the full model "
               "(figure 3).",
               "sweep_{level}/f{index}", level_sweep_json, 20, 1000),
)


for _sim in SIMULATIONS:

    rule:
        name:
            _sim.name
        input:
            code=SIM_CODE,
            table1=TABLE1,
        output:
            f"{{root}}/{_sim.path}.nc",
        log:
            f"{{root}}/logs/{_sim.path}.log",
        benchmark:
            f"{{root}}/benchmarks/{_sim.name}/{job_key(_sim.path)}.tsv"
        params:
            scene=_sim.scene,
        threads: 1
        resources:
            runtime=_sim.runtime,
            mem_mb=_sim.mem_mb,
        run:
            jobs.simulate(output, params, log)

    workflow.get_rule(_sim.name).docstring = _sim.doc
