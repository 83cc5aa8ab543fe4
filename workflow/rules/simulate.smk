# Simulations: one netCDF file per scene. The full scene goes through params (JSON), so a
# config change reruns exactly the runs it alters; the package code and Table 1 are inputs.


rule simulate:
    """A Table 1 material at an integer depth in mm, e.g. results/runs/N2_L037.nc."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/runs/{material}_L{depth}.nc",
    log:
        "{root}/logs/runs/{material}_L{depth}.log",
    params:
        scene=scene_run,
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


rule simulate_sweep:
    """Permeability-sweep point {index}: a synthetic particle diameter (figure 3)."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/sweep/f{index}.nc",
    log:
        "{root}/logs/sweep/f{index}.log",
    params:
        scene=scene_sweep,
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


rule simulate_field:
    """A run that also records the pressure field p(x, t) (figure 6)."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/field/{material}_L{depth}.nc",
    log:
        "{root}/logs/field/{material}_L{depth}.log",
    params:
        scene=scene_field,
    threads: 1
    resources:
        runtime=30,
        mem_mb=2000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"


rule simulate_porosity:
    """A Table 1 material with its porosity scaled by 1 -/+ the tag's percent (claim M1)."""
    input:
        code=SIM_CODE,
        table1=TABLE1,
    output:
        "{root}/porosity/{material}_L{depth}_eps{tag}.nc",
    log:
        "{root}/logs/porosity/{material}_L{depth}_eps{tag}.log",
    params:
        scene=scene_porosity,
    threads: 1
    resources:
        runtime=20,
        mem_mb=1000,
    conda:
        "../envs/shockbed.yaml"
    script:
        "../scripts/simulate.py"
