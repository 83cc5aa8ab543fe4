$schema: "https://json-schema.org/draft/2020-12/schema"
title: shockbed workflow config
description: >
  Scientific parameters of the pipeline (config/config.yaml). Checked with
  snakemake.utils.validate before any job runs. Types and ranges are checked here;
  the choices of the model and numerics options (flux, limiter, drag, ...) and the
  cross-field rules (probe G above the layer, ...) are checked by shockbed.scene.Scene
  when the workflow builds every scene, also before any job runs.

$defs:
  material:
    type: string
    pattern: "^N[1-5]$"
  materials:
    type: array
    items: {$ref: "#/$defs/material"}
    minItems: 1
    uniqueItems: true
  depth:
    description: layer depth in integer mm (run files are named L{depth:03d})
    type: integer
    minimum: 1
    maximum: 140
  positive:
    type: number
    exclusiveMinimum: 0

  scene:
    description: defaults of every run, the sections of shockbed.scene.Scene (layer excluded)
    type: object
    additionalProperties: false
    properties:
      ms: {type: number, exclusiveMinimum: 1, maximum: 5}
      ambient:
        type: object
        additionalProperties: false
        properties:
          p1: {type: number, minimum: 1.0e+3, maximum: 1.0e+7, description: Pa}
          T1: {type: number, minimum: 150, maximum: 1000, description: K}
      probes:
        type: object
        additionalProperties: false
        properties:
          G_mm: {type: number, minimum: 0, maximum: 2000}
          T1_mm: {type: number, minimum: 0, maximum: 2000}
          T2_mm: {type: number, minimum: 0, maximum: 2000}
          T3_mm: {type: number, minimum: 0, maximum: 2000}
          T4_mm: {type: number, minimum: 0, maximum: 2000}
      model:
        type: object
        additionalProperties: false
        properties:
          drag: {type: string, enum: [ergun, darcy, none]}
          heat_exchange: {type: string, enum: [colburn, none]}
          energy_source: {type: string, enum: [consistent, paper]}
          ergun_A: {type: number, minimum: 0, maximum: 1.0e+4}
          ergun_B: {type: number, minimum: 0, maximum: 100}
      numerics:
        type: object
        additionalProperties: false
        properties:
          cells_per_mm: {type: number, minimum: 0.05, maximum: 100}
          cfl: {type: number, exclusiveMinimum: 0, maximum: 1}
          flux: {type: string, enum: [hllc, hll, rusanov]}
          order: {type: integer, enum: [1, 2]}
          limiter: {type: string, enum: [minmod, vanleer, mc, superbee]}
          interface: {type: string, enum: [wellbalanced, naive]}
          sources: {type: string, enum: [exact, explicit]}
          time_integration: {type: string, enum: [hancock, ssprk2]}
      output:
        type: object
        additionalProperties: false
        properties:
          t_end_ms: {type: number, exclusiveMinimum: 0, maximum: 100}
          sample_us: {type: number, minimum: 0.01, maximum: 1000}
          field: {type: boolean}
          field_dt_us: {type: number, minimum: 0.1, maximum: 1.0e+4}
          field_dx_mm: {type: number, minimum: 0.01, maximum: 100}
          field_x_max_mm: {type: number, minimum: 1, maximum: 1.0e+5}
      geometry:
        type: object
        additionalProperties: false
        properties:
          column_mm: {type: number, minimum: 10, maximum: 1.0e+5}
          shock_offset_mm: {type: number, minimum: 0, maximum: 1.0e+4}

  permeability_sweep:
    description: figure 3 / claim R1, log-spaced Carman-Kozeny f of synthetic layers
    type: object
    additionalProperties: false
    properties:
      material: {$ref: "#/$defs/material"}
      depth_mm: {$ref: "#/$defs/depth"}
      f_min_mm2: {$ref: "#/$defs/positive"}
      f_max_mm2: {$ref: "#/$defs/positive"}
      points: {type: integer, minimum: 2, maximum: 100}

  field_runs:
    description: figure 6, runs recording the pressure field
    type: object
    additionalProperties: false
    properties:
      materials: {$ref: "#/$defs/materials"}
      depth_mm: {$ref: "#/$defs/depth"}
      output:
        type: object
        additionalProperties: false
        properties:
          field_dt_us: {type: number, minimum: 0.1, maximum: 1.0e+4}
          field_dx_mm: {type: number, minimum: 0.01, maximum: 100}
          field_x_max_mm: {type: number, minimum: 1, maximum: 1.0e+5}

  porosity_study:
    description: claim M1, porosity scaled by (1 + change)
    type: object
    additionalProperties: false
    properties:
      materials: {$ref: "#/$defs/materials"}
      depth_mm: {$ref: "#/$defs/depth"}
      relative_changes:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, minimum: -0.5, maximum: 0.5, not: {const: 0}}

  depths:
    type: array
    items: {$ref: "#/$defs/depth"}
    minItems: 1
    uniqueItems: true

type: object
additionalProperties: false
required: [materials, depths_mm, scene, permeability_sweep, field_runs, porosity_study]
properties:
  materials: {$ref: "#/$defs/materials"}
  depths_mm: {$ref: "#/$defs/depths"}
  scene:
    allOf:
      - {$ref: "#/$defs/scene"}
      - required: [ms, ambient, probes, model, numerics, output]
  permeability_sweep:
    allOf:
      - {$ref: "#/$defs/permeability_sweep"}
      - required: [material, depth_mm, f_min_mm2, f_max_mm2, points]
  field_runs:
    allOf:
      - {$ref: "#/$defs/field_runs"}
      - required: [materials, depth_mm]
  porosity_study:
    allOf:
      - {$ref: "#/$defs/porosity_study"}
      - required: [materials, depth_mm, relative_changes]
  smoke:
    description: overrides for `snakemake smoke` (merged over the sections above)
    type: object
    additionalProperties: false
    properties:
      materials: {$ref: "#/$defs/materials"}
      depths_mm: {$ref: "#/$defs/depths"}
      scene: {$ref: "#/$defs/scene"}
      permeability_sweep: {$ref: "#/$defs/permeability_sweep"}
      field_runs: {$ref: "#/$defs/field_runs"}
      porosity_study: {$ref: "#/$defs/porosity_study"}
