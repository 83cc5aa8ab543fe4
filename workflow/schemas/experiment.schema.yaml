$schema: "https://json-schema.org/draft/2020-12/schema"
title: shockbed experiment file
description: >
  One's own shock-tube experiment (config/experiments/*.yaml): the scenes to run and the
  measured trace files to set beside them. Checked by shockbed.experiment.load before any
  job runs; the scene sections are checked field by field by shockbed.scene.Scene, the
  trace files by shockbed.traces.read_trace.
type: object
additionalProperties: false
required: [name, scene, shots]
properties:
  name:
    description: the experiment's name; outputs under results/experiments/<name>/
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
  description: {type: string}
  output_dir:
    description: output folder (default results/experiments/<name>)
    type: string
  scene:
    description: >
      the scene every shot starts from: the sections of shockbed.scene.Scene (ms, layer,
      gas, ambient, probes, model, numerics, output, geometry); defaults are the paper's
    type: object
    required: [layer]
    properties:
      layer: {type: object, required: [material, depth_mm]}
  metrics:
    type: object
    additionalProperties: false
    properties:
      reflection_probe: {type: string, description: "probe above the layer for C_R, C_E (default G)"}
      endwall_probe:
        type: [string, "null"]
        description: "end-wall probe for the linear section (default T4; null: none, e.g. a bed off the end-wall)"
      test_time_ms: {type: number, exclusiveMinimum: 0, maximum: 100, description: "default 3"}
  shots:
    type: array
    minItems: 1
    items:
      type: object
      additionalProperties: false
      required: [id]
      properties:
        id: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"}
        description: {type: string}
        set:
          description: "dotted scene overrides of this shot, e.g. {ms: 1.45, layer.depth_mm: 200}"
          type: object
        traces:
          description: measured trace files (shockbed.traces format), relative to this file
          type: array
          items: {type: string}
