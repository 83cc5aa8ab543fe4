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

# Issue 4, numerical studies (not the paper's): speed against accuracy (target work_precision)
# and where the methods fail (target stability). Outputs under results/studies/ and
# results/figures/{work_precision,stability}.png. Logic: shockbed.studies.
numerics_studies:
  work_precision:
    materials: [N2, N4]         # a high- and a low-permeability layer
    depth_mm: 50
    column_mm: 750.0            # the far-boundary reflection reaches G after t_end (checked)
    t_end_ms: 3.5               # the 3 ms test time after the reflection at G
    levels_cells_per_mm: [0.5, 1, 2, 4, 8]   # must contain scene.numerics.cells_per_mm
    reference_cells_per_mm: 32  # 8x the production grid, production scheme
    methods:                    # keys left out take the production scene's numerics
      - {order: 1}              # first-order HLLC (Godunov)
      - {limiter: minmod}
      - {}                      # the production scheme (HLLC, MUSCL-Hancock, van Leer)
      - {limiter: mc}
      - {limiter: superbee}
      - {flux: hll}
      - {flux: rusanov}
      - {time_integration: ssprk2, cfl: 0.5}
      - {sources: explicit}
    sod_cells: [100, 200, 400, 800, 1600, 3200, 6400]
    timing_repeats: 3           # runs shorter than repeat_below_s: fastest of this many
    repeat_below_s: 1.0         # longer runs are timed once: they cost the most
    timing_tie_tolerance: 0.25  # cost ratios within 25 % of 1 are ties (shared machine)
  stability:
    tv_growth_max: 0.25         # Sod: TV(v)/TV(v_exact) - 1 above this is oscillating
    overshoot_max: 0.05         # Sod: excursion beyond the exact range, fraction of it
    trace_tv_excess_max: 0.02   # sources: TV excess of in-layer traces over exact sources
    spurious_velocity_max: 1.0e-6   # gas at rest: max |u| / a above this is a failure
    cfl:
      values: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2]
      sod_cells: 1600
      fluxes: [hllc, hll, rusanov]
      reconstructions: [o1, minmod, vanleer, mc, superbee]
      time_integrations: [hancock, ssprk2]
    sources:                    # synthetic layers: the diameter sets the source stiffness
      material: N4
      depth_mm: 30
      column_mm: 200.0
      t_end_ms: 0.6
      entry_probe: T1           # moved just below the surface: the largest in-layer speed
      entry_probe_depth_mm: 0.5
      d_mm: [0.01, 0.02, 0.05, 0.1, 0.2, 0.45, 1.0, 2.0, 5.0, 10.0, 20.0]
      cells_per_mm: [0.5, 2, 4]
    interface:
      interfaces: [wellbalanced, naive]
      rest_eps: [0.3, 0.4, 0.6, 0.8]   # closed 0.4 m tube at rest, layer in its first part
      rest_cells: 400
      rest_layer_fraction: 0.375
      rest_t_end_ms: 8.0
      materials: [N2, N4]       # the shock scene: spurious velocity before t = 0, C_R
      depth_mm: 50
      column_mm: 300.0
      t_end_ms: 1.0
      shock_offset_mm: 100.0    # 0.2 ms of rest before the shock arrives
      entry_probe: T1
      entry_probe_depth_mm: 1.0
      cells_per_mm: [1, 2, 4, 8]
    mach:
      materials: [N2, N4]
      interfaces: [wellbalanced, naive]
      ms: [1.05, 1.3, 1.6, 2.0, 2.5, 3.0, 4.0, 5.0]
      depth_mm: 30
      column_mm: 200.0
      t_end_ms: 0.6
      cells_per_mm: 2

# Issue 5, model studies (not figures of the paper). Targets model_hierarchy, shock_tube_study,
# uncertainty_study; outputs under results/studies/ and results/figures/. Logic: shockbed.studies.
# The hierarchy study is a checkpoint: its per-figure choice (results/studies/model_choice.csv)
# decides the model level of every figure's runs.
model_studies:
  cells_per_mm: 2.0             # study grid (tests/test_hierarchy.py: same decisions as 4 cells/mm)
  materials: [N1, N2, N3, N4, N5]
  depths_mm: [10, 15, 22, 30, 37, 50, 65, 84, 100, 120, 138]   # every production depth
  levels:                       # the hierarchy, as scene overrides; `full` (the paper's model) is the reference
    full: {}
    adiabatic: {model.heat_exchange: none}
    isothermal: {model.heat_exchange: isothermal}
    darcy: {model.drag: darcy}
    filtration: {model.equations: filtration}
  alternatives:                 # modelling choices of physics.md: reported, never chosen
    energy_paper: {model.energy_source: paper}
    ergun_B4: {model.ergun_B: 4.0}
    nusselt_2: {model.nusselt_floor: "2"}
    nusselt_wakao: {model.nusselt_floor: wakao}
  alternative_depths_mm: [37, 138]   # the alternatives' depths (on report_materials)
  # Models more complete than the paper's: studied on every study material and depth, compared
  # with `full` from their production runs, reported (which figures need a moving skeleton:
  # model_beyond.csv, skeleton_needed), never chosen. The deformable level's production runs (every material
  # and depth, results/runs_deformable/) are drawn beside the rigid model in figures 5-13, at
  # the scene's ASSUMED skeleton wave speed (model.skeleton_wave_speed, default 200 m/s).
  beyond:
    # the production deformable level (figures 5-13, the ledger's C1-C7, X1): side-wall
    # friction mu_w = 0.3, ASSUMED (glass and ceramic beads on steel or aluminium walls give
    # 0.2-0.4 in shear-cell wall tests: Nedderman 1992, Statics and Kinematics of Granular
    # Materials, ch. 3, from memory, not checked against the text; no stored source gives it:
    # docs/deformable.md, "Cited values, checked"), with Janssen's K = 0.5 (Jaky's at-rest
    # K0 in its simplified form, 1 - sin 30 deg; the scene's default) and the paper's 31 mm
    # tube; the elastic law (the plastic law, model.skeleton_law, is an option set of the
    # compaction and convergence studies); no compaction viscosity; the grains' continuous flux (numerics.grain_flux: the
    # one whose free top converges on Schanz & Cheng's exact column, and whose first T5
    # maximum is converged at 2 cells/mm in 13 of 16 cases against 5 for Lax-Friedrichs:
    # docs/deformable.md)
    deformable: {model.skeleton: deformable, model.wall_friction: 0.3, numerics.grain_flux: continuous}
  # Levels studied on every material (the candidates of the choice). The Euler levels save
  # 8-20 % of a run (measured, results/studies/model_hierarchy_summary.csv): less than their
  # own validation would cost, so they and the alternatives are reported on report_materials.
  full_coverage: [filtration]
  report_materials: [N2]
  tolerances:                   # fixed before the study: a level is used only within all of them
    trace: 0.01                 # mean |p - p_full| over a trace, fraction of p5 - p1
    C_R: 0.01                   # absolute (1 % of the P6 - P2 scale it is normalised by)
    C_E: 0.01                   # absolute (1 % of P6)
    slope: 0.01                 # relative, linear part of T4
    origin_s: 3.0e-5            # 1 % of the 3 ms test time

# The full tube of section 2 against the short scene, on one grid: when do they part by more
# than `threshold` at G and T4 (the end of the test time)? Diaphragm ratio: ideal relation.
shock_tube:
  cases: [[N2, 37], [N2, 138]]  # R2's depth and R3's, S2's (N2: the earliest T4 departure)
  cells_per_mm: 2.0
  t_end_ms: 8.0                 # past the end of the test time
  threshold: 0.005
  sustain_us: 50.0              # a departure lasts this long (not a shock one sample early)
  geometry: {channel_mm: 1500.0, driver_mm: 800.0}

# Input uncertainty: one-at-a-time perturbations on a coarse grid, deltas added to the
# production values (bands on figures 3, 5, 9-13) and ranked (results/studies/sensitivity.csv).
uncertainty:
  cells_per_mm: 1.0             # tests/test_uncertainty.py: B's effect within 20 % of 2 cells/mm
  materials: [N1, N2, N3, N4, N5]
  depths_mm: [37, 138]          # figure 3's depth and figure 5's; bands on figures 9-13 at both
  trace_cases: [[N2, 138], [N4, 138]]   # figure 5's traces
  trace_probes: [T3, T4]
  inputs:
    ergun_B: [4.0]              # the text's 1.8 against eq. [14]'s 4.0
    eps_abs: [-0.01, 0.01]      # Table 1 gives eps to 0.01
    d_mm_abs:                   # N1-N3: d to 0.01 mm; N4, N5: ASSUMED sieve half-width 0.05 mm
      {N1: 0.01, N2: 0.01, N3: 0.01, N4: 0.05, N5: 0.05}
    p1_Pa: [0.99e+5, 1.02e+5]   # ASSUMED laboratory range of the ambient pressure
    T1_K: [288.0, 298.0]        # ASSUMED laboratory range (15-25 C)
    probe_shift_mm: [-5.0, 5.0] # G, T1, T2, T3 moved together (T4 is on the end-wall)

# Issue 11, the compaction study (not a figure of the paper; target compaction_study, not in
# `all`): claims C1-C7 and X1 of the deformable-skeleton level (every reading) against the
# skeleton's physics: each option set (named deformable scene overrides, parsed as
# convergence_study's) at each skeleton wave speed model.skeleton_wave_speed, each c_s and the
# rigid model run at every depth of the set to the scene's t_end (C4 reads 5-6 ms). One job
# per option set and material. Outputs results/studies/compaction{,_runs,_c1_region}.csv,
# compaction.md, results/figures/compaction{,_stiffness}.png. Logic: shockbed.studies.compaction.
compaction_study:
  cells_per_mm: 2.0             # study grid, as model_studies (verdicts at 200 m/s: same as 4 cells/mm)
  materials: [N1, N2, N3, N4, N5]   # C3's L* is per material; C1, C4 need N2 and N4
  depths_mm: [10, 15, 22, 30, 37, 50, 65, 84, 100, 120, 138]   # every production depth (C2, C3)
  # the default 200 m/s is uncertain by a factor of about 2 (docs/deformable.md): 100-400 m/s;
  # 50 m/s: the sources' softest (dry sand near the surface, ~40 m/s); 800 and 1600 m/s: a
  # stiffer skeleton, towards the rigid limit
  wave_speeds_m_s: [50, 100, 200, 400, 800, 1600]
  # named sets of deformable scene overrides (dotted scene fields), each with an optional subset
  # (materials, depths_mm, wave_speeds_m_s; default the lists above). The first, elastic, is
  # the full grid (today's study bit for bit). The others run the documented subset: all five
  # materials (C7), depths 22, 37, 84, 138 mm (C1, C4-C7 read 37 and 138; C2, C3 on four
  # depths: an L* resolved to those four only), c_s 50, 200, 800, 1600 m/s (the decades of
  # the full range): 5 x 4 x (4 + 1 rigid) = 100 runs a set against 385 for the full grid.
  option_sets:
    # the production level (model_studies.beyond.deformable: elastic law, mu_w = 0.3)
    - {name: production, overrides: {}}
    # the level without side-wall friction: the lossless elastic skeleton of before
    - {name: frictionless, overrides: {model.wall_friction: 0.0}, <<: &subset {depths_mm: [22, 37, 84, 138], wave_speeds_m_s: [50, 200, 800, 1600]}}
    # side-wall friction mu_w (ASSUMED range 0.2-0.5 around the production 0.3)
    - {name: friction_01, overrides: {model.wall_friction: 0.1}, <<: *subset}
    - {name: friction_05, overrides: {model.wall_friction: 0.5}, <<: *subset}
    # compaction viscosity 1e3 Pa s: the geometric middle of the issue's documented range
    # 1e2-1e4 Pa s (ASSUMED, docs/deformable.md)
    - {name: viscous, overrides: {model.compaction_viscosity: 1000.0}, <<: *subset}
    # per-material stiffness after Hertz-Mindlin, c_s the reference N2's (grain moduli ASSUMED:
    # data/grain_moduli.csv)
    - {name: hertz, overrides: {model.skeleton_wave_speed_scaling: hertz}, <<: *subset}
    # the production level with the Lax-Friedrichs grain flux of sessions 1-4: the verdicts'
    # sensitivity to the grains' scheme
    - {name: lax_friedrichs, overrides: {numerics.grain_flux: lax_friedrichs}, <<: *subset}
    # the plastic law (irreversible compaction, unloading ratio 5: ASSUMED, docs/deformable.md),
    # with the production friction and without it, on the production grain flux
    - {name: plastic, overrides: {model.skeleton_law: plastic}, <<: *subset}
    - {name: plastic_frictionless, overrides: {model.skeleton_law: plastic, model.wall_friction: 0.0}, <<: *subset}

# Issue 18, the convergence study (target convergence_study, not in `all`: cost): the
# deformable level's readings (first T5 maximum, compaction-front arrival, T4/T3, T4 rate
# over the rigid section, wall-cell packing, claim margins C1 and C2) on each grid, their
# observed order and whether the production grid (2 cells/mm, model_studies.cells_per_mm)
# is within tolerance of the finest. Outputs results/studies/convergence{,_runs}.csv and
# convergence.md. Logic: shockbed.studies.convergence.
convergence_study:
  cells_per_mm: [1.0, 2.0, 4.0, 8.0]
  production_cells_per_mm: 2.0
  materials: [N2, N4]           # C1 reads N2 and N4 at 138 mm
  depths_mm: [37, 138]
  wave_speeds_m_s: [50, 200, 800, 1600]
  # named sets of deformable-level scene overrides over the production level's
  option_sets:
    - {name: production, overrides: {}}                            # mu_w = 0.3
    - {name: frictionless, overrides: {model.wall_friction: 0.0}}  # the lossless elastic level
    - {name: plastic, overrides: {model.skeleton_law: plastic}}    # irreversible compaction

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
  numerics_studies:
    work_precision:
      levels_cells_per_mm: [0.5, 1]
      reference_cells_per_mm: 2
      methods: [{order: 1}, {}, {time_integration: ssprk2, cfl: 0.5}, {sources: explicit}]
      sod_cells: [100, 200, 400]
      timing_repeats: 1
    stability:
      cfl: {values: [0.4, 0.8, 1.2], sod_cells: 200, fluxes: [hllc],
            reconstructions: [o1, vanleer]}
      sources: {d_mm: [0.01, 0.45], cells_per_mm: [0.5]}
      interface: {rest_eps: [0.4], rest_cells: 100, rest_t_end_ms: 2.0, materials: [N4],
                  cells_per_mm: [1]}
      mach: {materials: [N4], interfaces: [wellbalanced], ms: [1.3, 3.0], cells_per_mm: 1}
  model_studies:
    cells_per_mm: 1.0
    materials: [N2, N4]
    depths_mm: [37, 138]
    alternative_depths_mm: [138]
    report_materials: [N2]
  shock_tube:
    cases: [[N2, 37]]
    cells_per_mm: 1.0
  uncertainty:
    cells_per_mm: 0.5
    materials: [N2, N4]
    depths_mm: [37, 138]
  compaction_study:
    cells_per_mm: 1.0
    materials: [N2, N4]
    depths_mm: [37, 138]
    wave_speeds_m_s: [200, 1600]
    # a tiny subset of the option sets: the code path of a second set and of the hertz scaling
    option_sets:
      - {name: production, overrides: {}}
      - {name: hertz, overrides: {model.skeleton_wave_speed_scaling: hertz}, wave_speeds_m_s: [200]}
  convergence_study:
    cells_per_mm: [0.5, 1.0, 2.0]
    production_cells_per_mm: 1.0
    materials: [N2, N4]
    depths_mm: [37]
    wave_speeds_m_s: [200]
    option_sets:
      - {name: production, overrides: {}}
