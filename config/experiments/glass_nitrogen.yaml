# Example experiment: a 250 mm bed of 2 mm glass beads in nitrogen, hit by an Ms = 1.5 shock.
# NOT an experiment of the paper, and there is NO measured data: the shot lists no trace
# files (none may be invented). Add your own recorded traces (format: shockbed.traces) under
# `traces:` of a shot. Run: snakemake -j2 experiment --config experiment=config/experiments/glass_nitrogen.yaml
name: glass_nitrogen
description: >
  2 mm soda-lime glass beads, 250 mm bed in a 300 mm test section, nitrogen at 1 bar and
  293 K, incident shock Ms = 1.5; transducers at heights of one's own choosing.
scene:
  ms: 1.5
  gas: {preset: nitrogen}
  ambient: {p1: 1.0e+5, T1: 293.0}
  layer:
    material: custom
    depth_mm: 250.0
    d_mm: 2.0
    rho_p_g_cm3: 2.5          # ASSUMPTION: soda-lime glass
    eps: 0.38                 # ASSUMPTION: random packing of monodisperse spheres
    solid_cp: 840.0           # ASSUMPTION: soda-lime glass near 300 K, J/(kg K)
  geometry: {test_section_mm: 300.0, column_mm: 1200.0}
  probes:                     # mm from the end-wall (ASSUMED heights)
    G_mm: 320.0               # side wall, 70 mm above the bed
    S1_mm: 200.0              # side wall, inside the bed
    S2_mm: 120.0
    S3_mm: 40.0
    E_mm: 0.0                 # end-wall
  numerics: {cells_per_mm: 4.0}
  output: {t_end_ms: 6.0, sample_us: 2.0}
metrics:
  reflection_probe: G
  endwall_probe: E
  test_time_ms: 3.0
shots:
  - id: ms150
    description: the scene as above
    traces: []
