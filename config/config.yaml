# Scientific parameters of the replication of the 1997 paper "Gas filtration
# during the impact of weak shock waves on granular layers". Workflow mechanics (paths,
# cores, cluster) live in the Snakefile and profiles/, not here.
# Validated against workflow/schemas/config.schema.yaml before any job runs.

# Table 1 materials simulated (ids of data/table1.csv); figures need all five.
materials: [N1, N2, N3, N4, N5]

# Layer depths L in mm (integers; run files are {material}_L{depth:03d}.nc).
# 22/84 (figure 2), 37 (figure 3) and 138 (figures 4-6) are required.
depths_mm: [10, 15, 22, 30, 37, 50, 65, 84, 100, 120, 138]

# Defaults of every run: the sections of shockbed.scene.Scene (the layer is set per run).
scene:
  ms: 1.3                       # incident shock Mach number (paper)
  ambient:                      # ASSUMPTION: the paper gives neither value
    p1: 1.0e+5                  # Pa
    T1: 293.0                   # K
  probes:                       # mm above the end-wall; ASSUMPTION except T3 (18 mm) and T4
    G_mm: 160.0
    T1_mm: 98.0
    T2_mm: 58.0
    T3_mm: 18.0
    T4_mm: 0.0
  model:                        # the paper's model; the same for every material and depth
    drag: ergun
    heat_exchange: colburn
    energy_source: consistent
    ergun_A: 180.0
    ergun_B: 1.8
  numerics:
    cells_per_mm: 4.0
    cfl: 0.8
    flux: hllc
    order: 2
    limiter: vanleer
    interface: wellbalanced
    sources: exact
  output:
    t_end_ms: 6.0               # 3 ms test time after the reflection, with margin
    sample_us: 2.0              # the paper sampled at 500 kHz
  geometry:
    column_mm: 1200.0           # gas column above the layer up to the transmissive end
    shock_offset_mm: 5.0

# Figure 3 / claim R1: synthetic layers of the base material with the particle diameter
# varied so that the Carman-Kozeny permeability spans f_min..f_max (log spaced).
permeability_sweep:
  material: N2
  depth_mm: 37
  f_min_mm2: 1.0e-4
  f_max_mm2: 2.0e-2
  points: 10

# Figure 6: runs that also record the pressure field p(x, t).
field_runs:
  materials: [N2, N4]
  depth_mm: 138
  output:
    field_dt_us: 10.0
    field_dx_mm: 1.0

# Claim M1: the Table 1 porosity scaled by (1 + change), everything else unchanged.
porosity_study:
  materials: [N2, N4]
  depth_mm: 37
  relative_changes: [-0.10, 0.10]

# `snakemake smoke`: merged over the sections above (lists replaced), outputs under
# results/smoke/. A coarse grid that exercises every rule in well under two minutes.
smoke:
  depths_mm: [22, 37, 84, 138]
  scene:
    numerics:
      cells_per_mm: 1.0
    output:
      sample_us: 10.0           # shorter traces: faster metrics and plots
  permeability_sweep:
    points: 3
  porosity_study:
    materials: [N2]
    relative_changes: [0.10]
