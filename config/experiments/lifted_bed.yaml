# A bed lifted by a shock: the experiment of Rogue, Rodriguez, Haas & Saurel (1998), "Experimental
# and numerical investigation of the shock-induced fluidization of a particles bed", Shock Waves
# 8: 29-45. A vertical shock tube, both ends closed; the shock runs UPWARD into a bed of glass
# beads that rests on a grid, lifts it and expands it.
# NO measured trace ships with this file and none may be invented: the shots list no trace
# files. A comparison with the paper's measured traces is left to be made on the landed code,
# so NO parameter is chosen for this case: the drag law, the stress law and its stiffness are
# the defaults of every scene.
# Run: snakemake -j2 experiment --config experiment=config/experiments/lifted_bed.yaml
#
# Numbers: [R98] = Rogue et al. 1998 as issue 17 quotes them (bed, tube, driver, bed position,
# gauges, Ms, ambient); [issue] = the bead properties as issue 17 gives them; [code] = how the
# code's frame places them; [default] = the package's defaults, not chosen here.
#
# The code's frame: x in mm from the end-wall (x = 0), here the TOP end of the tube; the
# driver's closed end is the bottom, x = 4500. The bed's lower face, 1350 mm from the driver
# end [R98], is the far face x = 4500 - 1350 = 3150 (the face the shock hits first: t = 0);
# its upper face, the near face, is at 3150 - 20 = 3130 = geometry.layer_offset_mm.
name: lifted_bed
description: >
  Rogue et al. (1998): a 20 mm bed of 1.5 mm soda-lime glass beads (solid fraction 0.65) on a
  grid in a vertical tube 4.5 m long closed at both ends, driver 1.0 m; an Ms = 1.31 shock in
  air at 1 bar and 290 K runs upward into the bed's lower face, 1.35 m from the driver end;
  gauges 110 mm below and 718 mm above the bed. Two levels: the rigid bed (the paper's
  model, fixed) and the deformable one (free).
scene:
  ms: 1.31                    # [R98] incident shock Mach number (about 1.31)
  ambient: {p1: 1.0e+5, T1: 290.0}   # [R98] air at 1 bar and 290 K
  gas: {preset: air}
  layer:
    material: custom
    depth_mm: 20.0            # [R98] bed height 20 mm
    d_mm: 1.5                 # [issue] bead diameter 1.5 mm
    eps: 0.35                 # [issue] solid fraction 0.65 (well-shaken glass beads)
    rho_p_g_cm3: 2.5          # [issue] soda-lime glass
    solid_cp: 840.0           # [issue] J/(kg K)
  geometry:
    tube: shock_tube          # [R98] closed driver, far end closed
    channel_mm: 3500.0        # [code] end-wall (top) to the diaphragm: 4500 - 1000
    driver_mm: 1000.0         # [R98] driver 1.0 m
    test_section_mm: 3500.0   # [code] the bed may sit anywhere in the channel
    layer_offset_mm: 3130.0   # [code] top of the tube to the bed's upper face
    gravity_m_s2: -9.81       # [code] the shock runs upward: gravity points away from the end-wall
    # diaphragm_ratio: none   # [default] p4/p1 from the ideal shock-tube relation for ms
  probes:                     # mm from the end-wall (the top)
    G_mm: 3260.0              # [R98] 110 mm below the bed's lower face (ahead of the bed)
    D_mm: 2412.0              # [R98] 718 mm above the bed's upper face (downstream)
    T1_mm: null               # the paper's (1997) in-layer and end-wall probes: not in this tube
    T2_mm: null
    T3_mm: null
    T4_mm: null
  numerics: {cells_per_mm: 4.0}   # [default] the production grid (dx = 0.25 mm: 80 cells in the bed)
  output: {t_end_ms: 8.0, sample_us: 2.0}   # 8 ms after the shock reaches the bed (issue 17)
metrics:
  reflection_probe: G         # C_R, C_E at the gauge ahead of the bed
  endwall_probe: null         # no end-wall probe in this tube
  # test_time_ms: [default] 3 ms, the 1997 paper's window
shots:
  - id: rigid
    description: the rigid bed (the 1997 paper's model, the bed held fixed)
    traces: []
  - id: deformable
    description: >
      the deformable level, grains free (runs once the deformable level computes a layer off
      the end-wall, issue 17's free faces; until then the run stops with a clear message)
    set:
      model.skeleton: deformable
      # the stress law's packing limit must lie above the bed's 0.65: the densest packing of
      # equal spheres, pi / (3 sqrt 2) = 0.7405 (Kepler's conjecture, Hales 2005, Annals of
      # Mathematics 162: 1065-1185), an upper bound, not a fit
      model.skeleton_phi_max: 0.74
    traces: []
