$schema: "http://json-schema.org/draft-07/schema#"
description: >-
  The workflow config (config/config.yaml merged with a profile overlay). Checked when the
  Snakefile is parsed; an error names the key. Engine run keys under `run:` are checked by
  the engine itself (docs/shear.md), which names file, line and key.
type: object
additionalProperties: false
required: [profile, build_dir, seed, threads, main, crushing, fragments, figures]

definitions:
  stress_kPa:
    type: number
    exclusiveMinimum: 0
    maximum: 100000
  stresses:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/definitions/stress_kPa"}
  group:
    type: string
    pattern: "^(unbreakable|q[0-9]+\\.[0-9]{2})$"
  breakable_group:
    type: string
    pattern: "^q[0-9]+\\.[0-9]{2}$"
  threads:
    type: integer
    minimum: 1
    maximum: 1024
  engine_run:
    description: engine run keys (docs/shear.md); seed, axial_stress_kPa and description are set per run
    type: object
    propertyNames:
      enum: [box, specimen, contact, dynamics, compression, consolidation, servo, shear, output, run]
    properties:
      shear:
        type: object
        properties:
          velocity_mm_s: {type: number, exclusiveMinimum: 0}
          displacement_mm: {type: number, exclusiveMinimum: 0}

properties:
  profile:
    description: profile name; outputs go to results/<profile>/
    type: string
    pattern: "^[A-Za-z0-9_-]+$"
  description:
    type: string
  build_dir:
    description: CMake build folder; the engine is <build_dir>/engine/crushbox
    type: string
    minLength: 1
  seed:
    type: integer
    minimum: 0
  threads:
    type: object
    additionalProperties: false
    required: [prepare, shear, validation]
    properties:
      prepare: {$ref: "#/definitions/threads"}
      shear: {$ref: "#/definitions/threads"}
      validation: {$ref: "#/definitions/threads"}
  main:
    type: object
    additionalProperties: false
    required: [groups, axial_stresses_kPa, run]
    properties:
      groups:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/definitions/group"}
      axial_stresses_kPa: {$ref: "#/definitions/stresses"}
      seeds:
        description: >-
          specimen seeds of the main matrix (default [seed]); every seed shears every group at
          one stress from its own specimen, and the claims compare within a seed before pooling
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0}
      run: {$ref: "#/definitions/engine_run"}
  crushing:
    description: crushing keys shared by the breakable groups (docs/pipeline.md); q0_MPa comes from the group name
    type: object
    additionalProperties: false
    required: [inertial_mass_scaling]
    properties:
      weibull_modulus: {type: number, exclusiveMinimum: 0}
      d0_mm: {type: number, exclusiveMinimum: 0}
      d_lim_mm: {type: number, exclusiveMinimum: 0}
      deterministic: {type: boolean}
      check_every_steps: {type: integer, minimum: 1}
      growth_steps: {type: integer, minimum: 1}
      growth_ramp: {type: string, enum: [smoothstep, linear]}
      growth_pause_stress_ratio: {type: number, exclusiveMinimum: 0}
      inertial_mass_scaling: {type: boolean}
  validation:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      axial_stresses_kPa: {$ref: "#/definitions/stresses"}
      run: {$ref: "#/definitions/engine_run"}
    if: {properties: {enabled: {const: true}}}
    then: {required: [axial_stresses_kPa, run]}
  rate:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      groups:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/definitions/group"}
      axial_stress_kPa: {$ref: "#/definitions/stress_kPa"}
      factors:
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
    if: {properties: {enabled: {const: true}}}
    then: {required: [groups, axial_stress_kPa, factors]}
  scaling:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      group: {$ref: "#/definitions/breakable_group"}
      axial_stress_kPa: {$ref: "#/definitions/stress_kPa"}
    if: {properties: {enabled: {const: true}}}
    then: {required: [group, axial_stress_kPa]}
  seeds:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      seeds:
        type: array
        minItems: 2
        uniqueItems: true
        items: {type: integer, minimum: 0}
      groups:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/definitions/group"}
      axial_stresses_kPa: {$ref: "#/definitions/stresses"}
    if: {properties: {enabled: {const: true}}}
    then: {required: [seeds, groups, axial_stresses_kPa]}
  vtk:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      kinds:
        type: array
        uniqueItems: true
        items: {enum: [main, ensemble, validation, rate, seed, scaling]}
      runs:
        description: run names to export instead of every run of `kinds`
        type: array
        uniqueItems: true
        items: {type: string}
  fragments:
    description: arguments of `crushbox fragments` for Fig. 6
    type: object
    additionalProperties: false
    required: [diameter_mm, seed, parent_id]
    properties:
      diameter_mm: {type: number, exclusiveMinimum: 0}
      seed: {type: integer, minimum: 0}
      parent_id: {type: integer, minimum: 0}
  figures:
    description: >-
      figure scripts figures/<name>.py to run, one rule each (the paper's figNN_<subject> and
      the issue-6 studies rate_independence, scaling_effect); a name is a rule name, so a
      lowercase identifier
    type: array
    uniqueItems: true
    items:
      type: string
      pattern: "^[a-z][a-z0-9_]*$"
