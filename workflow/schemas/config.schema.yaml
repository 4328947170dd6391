$schema: "https://json-schema.org/draft/2020-12/schema"
title: iceshear campaign configuration
description: >
  Checked by snakemake.utils.validate before any job starts; analysis/setup/checks.py adds the checks a
  schema cannot express (v_low < v_high, mu_fast <= mu_slow unless allowed, selected names defined,
  window inside the shear displacement) and the cross-value checks (time step vs the contact's
  stability limit, displacement vs flange, box vs blocks, ...; formulas in docs/pipeline.md).
type: object
definitions:
  positive: {type: number, exclusiveMinimum: 0}
  nonneg: {type: number, minimum: 0}
  style:
    type: object
    properties:
      color: {type: string}
      marker: {type: string}
      label: {type: string}
    additionalProperties: false
  case:
    type: object
    required: [law]
    properties:
      law: {type: string, enum: [constant, rate_dependent, rate_state]}
      mu: {$ref: "#/definitions/nonneg"}
      mu_slow: {$ref: "#/definitions/nonneg"}
      mu_fast: {$ref: "#/definitions/nonneg"}
      v_low: {$ref: "#/definitions/positive"}
      v_high: {$ref: "#/definitions/positive"}
      allow_mu_fast_above_slow: {type: boolean, default: false}
      # rate_state (docs/commands/tangential_model_rate_state.md)
      mu0: {$ref: "#/definitions/nonneg"}
      A: {$ref: "#/definitions/positive"}
      B: {$ref: "#/definitions/nonneg"}
      V0: {$ref: "#/definitions/positive"}
      Dc: {$ref: "#/definitions/positive"}
      t_c: {$ref: "#/definitions/nonneg"}
      evolution: {type: string, enum: [aging, slip_time]}
      mu_max: {$ref: "#/definitions/positive"}
      v_init_min: {$ref: "#/definitions/positive"}
      style: {$ref: "#/definitions/style"}
    additionalProperties: false
    allOf:
      - if: {properties: {law: {const: constant}}}
        then: {required: [mu]}
      - if: {properties: {law: {const: rate_dependent}}}
        then: {required: [mu_slow, mu_fast, v_low, v_high]}
      - if: {properties: {law: {const: rate_state}}}
        then: {required: [mu0, A, B, V0, Dc, t_c, evolution, mu_max, v_init_min]}
  size:
    type: object
    required: [width, height, resolution, ratio, dt]
    properties:
      width: {$ref: "#/definitions/positive"}
      height: {$ref: "#/definitions/positive"}
      resolution: {type: integer, minimum: 1, maximum: 50}
      ratio: {type: number, minimum: 1}
      # smoother clumps (analysis/setup/geometry.py): spheres on the perimeter only, of radius corner_radius
      # (0 = the grid's, from resolution and ratio)
      layout: {type: string, enum: [grid, perimeter], default: grid}
      corner_radius: {type: number, minimum: 0, default: 0.0}
      # block model (docs/superquadric.md): clump = multisphere templates (layout, resolution, ratio);
      # superquadric = one flat-faced superquadric per block, blockiness n (>= 12 loses contacts), run by
      # the superquadric engine build (engine.binary_superquadric)
      block_model: {type: string, enum: [clump, superquadric], default: clump}
      blockiness: {type: number, minimum: 4, maximum: 10, default: 8}
      # templates 180/N degrees apart; at most 12: multisphere types 1..12 are the blocks' (13 is the
      # lid's, inputs/lib/lid_template.in) and inputs/lib/seeds.in has 12 block template seeds
      orientations: {type: integer, minimum: 1, maximum: 12, default: 12}
      # a number [s], or auto: numerics.dt_auto_fraction x the stability estimate dt_c (docs/pipeline.md)
      dt:
        if: {type: string}
        then: {const: auto}
        else: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3}
    additionalProperties: false
  name_list:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string, pattern: "^[A-Za-z0-9_.+-]+$"}
properties:
  friction_cases:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_.+-]+$"}
    additionalProperties: {$ref: "#/definitions/case"}
  block_sizes:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
    additionalProperties: {$ref: "#/definitions/size"}
  cases: {$ref: "#/definitions/name_list"}
  sizes: {$ref: "#/definitions/name_list"}
  seeds:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: integer, minimum: 1}
  box:
    type: object
    required: [length, target_height, thickness]
    properties:
      length: {$ref: "#/definitions/positive"}
      target_height: {$ref: "#/definitions/positive"}
      thickness: {$ref: "#/definitions/nonneg"}
      flange: {type: number, exclusiveMinimum: 0, default: 0.08}
      # optional; absent = the deck default 0.04 m (inputs/lib/vars.in zwall): half extent in z of the STL
      # wall panels; the scaling configurations scale it with the box so the panels' triangles keep their shape
      wall_half_depth: {$ref: "#/definitions/positive"}
    additionalProperties: false
  loading:
    type: object
    required: [sigma_n, shear_velocity, displacement]
    properties:
      sigma_n: {$ref: "#/definitions/nonneg"}
      shear_velocity: {$ref: "#/definitions/positive"}
      displacement: {$ref: "#/definitions/positive"}
      ramp_time: {type: number, minimum: 0, default: 0.05}
    additionalProperties: false
  material:
    type: object
    required: [density, normal_stiffness, tangential_stiffness, plastic_limit, damping_ratio, gravity, mu_pack]
    properties:
      density: {$ref: "#/definitions/positive"}
      normal_stiffness: {$ref: "#/definitions/positive"}
      tangential_stiffness: {$ref: "#/definitions/positive"}
      plastic_limit: {$ref: "#/definitions/positive"}
      damping_ratio: {type: number, minimum: 0, maximum: 1}
      tangential_damping: {type: boolean, default: true}
      gravity: {$ref: "#/definitions/nonneg"}
      mu_pack: {$ref: "#/definitions/nonneg"}
    additionalProperties: false
  numerics:
    type: object
    required: [settle_time, timeseries_interval, dump_interval, checkpoint_interval, progress_interval, histogram_interval]
    properties:
      settle_time: {$ref: "#/definitions/nonneg"}
      reconsolidation:
        type: object
        default: {enabled: true, min_time: 0.1, max_time: 2.0}
        properties:
          enabled: {type: boolean, default: true}
          min_time: {type: number, minimum: 0, default: 0.1}
          max_time: {type: number, exclusiveMinimum: 0, default: 2.0}
        additionalProperties: false
      timeseries_interval: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3}
      dump_interval: {$ref: "#/definitions/positive"}
      checkpoint_interval: {$ref: "#/definitions/positive"}
      progress_interval: {$ref: "#/definitions/positive"}
      histogram_interval: {$ref: "#/definitions/positive"}
      dt_safety: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.5}
      # dt: auto = this x dt_c; 0.29 gives the campaign's large-block 8e-6 s (docs/scaling.md)
      dt_auto_fraction: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.29}
      # optional; absent = the deck defaults (inputs/lib/vars.in): a block counts as at rest below
      # ke_block [J] of kinetic energy per block; the histogram's force bins [N] (fix contact/energy fbins)
      ke_block: {$ref: "#/definitions/positive"}
      histogram_force_range:
        type: array
        minItems: 2
        maxItems: 2
        items: {$ref: "#/definitions/positive"}
    additionalProperties: false
  analysis:
    type: object
    required: [force_window, sawtooth, bimodality, fig5_size, fig5_seed, specimen_seed, budget_tolerance, budget_windows]
    properties:
      force_window:
        type: array
        items: {$ref: "#/definitions/nonneg"}
        minItems: 2
        maxItems: 2
      sawtooth:
        type: object
        required: [drop_threshold, smooth_window]
        properties:
          drop_threshold: {type: number, exclusiveMinimum: 0, maximum: 1}
          smooth_window: {$ref: "#/definitions/positive"}
        additionalProperties: false
      bimodality:
        type: object
        required: [min_prominence, max_gap_ratio]
        properties:
          min_prominence: {type: number, exclusiveMinimum: 0, maximum: 1}
          max_gap_ratio: {type: number, exclusiveMinimum: 0, maximum: 1}
        additionalProperties: false
      fig5_size: {type: string}
      fig5_seed: {type: integer, minimum: 1}
      specimen_seed: {type: integer, minimum: 1}
      specimen_case: {type: string}
      fig4_panels:
        type: array
        items:
          type: array
          prefixItems: [{type: string}, {type: integer, minimum: 1}]
          minItems: 2
          maxItems: 2
      reference_case: {type: string, default: ratedep}
      finding1:
        type: object
        properties:
          comparable_to: {type: string, default: mu0.1}
          comparable_tolerance: {type: number, exclusiveMinimum: 0, default: 0.3}
          well_below:
            type: array
            items: {type: string}
            uniqueItems: true
            default: [mu0.4, mu0.7]
          well_below_ratio: {type: number, exclusiveMinimum: 0, default: 0.75}
        additionalProperties: false
      finding2:
        type: object
        properties:
          baseline: {type: string, default: mu0.1}
        additionalProperties: false
      finding3:
        type: object
        properties:
          baseline: {type: string, default: mu0.1}
          similar: {type: string, default: mu0.7}
          sigma: {type: number, exclusiveMinimum: 0, default: 0.3}
          min_lobe_ratio: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.01}
          max_saddle_ratio: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.8}
          min_separation: {type: number, minimum: 0, default: 0.5}
          rebin: {type: integer, minimum: 2, default: 2}
          low_speed: {type: number, exclusiveMinimum: 0, default: 1.0e-3}
        additionalProperties: false
      fig5_window:
        type: array
        items: {oneOf: [{$ref: "#/definitions/nonneg"}, {type: "null"}]}
        minItems: 2
        maxItems: 2
        default: [0.004, null]
      bootstrap:
        type: object
        properties:
          n_resamples: {type: integer, minimum: 100, default: 10000}
          level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
          rng_seed: {type: integer, minimum: 0, default: 2015}
          min_seeds: {type: integer, minimum: 2, default: 3}
        additionalProperties: false
      diagnostics:
        type: object
        properties:
          fast_speed: {type: number, exclusiveMinimum: 0, default: 0.1}
          spectrum_segment: {type: number, exclusiveMinimum: 0, default: 0.03}
          bump_band: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.2}
        additionalProperties: false
      budget_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1}
      budget_windows: {type: integer, minimum: 1}
    additionalProperties: false
  engine:
    type: object
    required: [binary, mpi_ranks, normal_model, tangential_model, energy]
    properties:
      binary: {type: string}
      binary_superquadric:
        type: string
        default: bin/liggghts-superquadric
        description: "the engine of block sizes with block_model superquadric (bash engine/build.sh superquadric)"
      normal_model: {type: string, enum: [evp, hooke/stiffness, hertz/stiffness]}
      tangential_model: {type: string, enum: [rate_dependent, history]}
      energy: {type: boolean}
      integrator:
        type: string
        enum: [planar, multisphere]
        default: planar
        description: "rigid-body integrator of the decks (-var integrator): planar = fix multisphere/planar (our engine, serial, bitwise the stock result, docs/commands/fix_multisphere_planar.md), multisphere = stock fix multisphere"
      mpi_ranks: {type: integer, minimum: 1}
    additionalProperties: false
  scaling:
    # what a scale of the scaling study (config/studies/scaling.yaml) scaled, read by the scaling report; no effect on a run
    type: object
    properties:
      series: {type: string}
      block_factor: {$ref: "#/definitions/positive"}
      box_factor: {$ref: "#/definitions/positive"}
      speed_factor: {$ref: "#/definitions/positive"}
      load_rule: {type: string, enum: [constant, lithostatic]}
    additionalProperties: false
  study:
    type: string
    enum: [campaign, dt_convergence, diagnostics, scaling, shape, bench]
    description: "the study a configuration runs (config/studies/<study>.yaml): `snakemake` without a target then makes its target (its report, {results}/report.md; workflow/rules/<study>.smk registers it) instead of the campaign's"
  diagnostics:
    # the diagnostics study (config/studies/diagnostics.yaml, workflow/rules/diagnostics.smk): each variant is
    # the campaign with its keys merged over the study's configuration, in {results}/<variant>/
    type: object
    required: [variants]
    properties:
      variants:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_.-]+$"}
        additionalProperties: {type: object, not: {anyOf: [{required: [results]}, {required: [study]}]}}
        description: "variant name -> the configuration keys it changes (validated, merged, as a campaign of its own)"
      baseline: {type: string, description: "the variant both sweeps start from"}
      drive: {type: array, items: {type: string}, description: "the drive-speed sweep's variants"}
      damping: {type: array, items: {type: string}, description: "the damping sweep's variants"}
    additionalProperties: false
  scales:
    # the scaling study (config/studies/scaling.yaml, workflow/rules/scaling.smk): each scale is the campaign with
    # the keys analysis.studies.scaling.scale_overrides gives it, in {results}/<scale>/
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9_.-]+$"}
    additionalProperties:
      type: object
      required: [series]
      properties:
        series: {type: string, enum: [reference, block, block_speed, box]}
        block: {$ref: "#/definitions/positive"}
        box: {$ref: "#/definitions/positive"}
        speed: {$ref: "#/definitions/positive"}
        seeds: {type: array, items: {type: integer, minimum: 1}, minItems: 1, uniqueItems: true}
        resources: {type: object}
        planned: {type: boolean, description: "not part of the study's target (a cluster's job); the report reads it once it ran"}
      additionalProperties: false
  shape:
    # the shape study (config/studies/shape.yaml, workflow/rules/shape.smk): each block model is the campaign with
    # its keys merged over the study's configuration, in {results}/<model>/, plus the roughness drag tests
    type: object
    required: [models]
    properties:
      size: {type: string, default: large, description: "the block size of the drag tests and the report"}
      drags:
        type: array
        items:
          type: array
          prefixItems: [{type: string, enum: [fixed, free, none]}, {type: number, minimum: 0}]
          minItems: 2
          maxItems: 2
        description: "the drag tests of every model: [bed, mu]"
      campaign: {type: [string, "null"], default: null, description: "a campaign root whose drops the report also tests against the bump period"}
      models:
        type: object
        minProperties: 1
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        additionalProperties: {type: object, not: {anyOf: [{required: [results]}, {required: [study]}]}}
    additionalProperties: false
  bench:
    # the benchmark (config/studies/bench.yaml, workflow/rules/bench.smk): tools/bench_contact.py as a rule
    type: object
    properties:
      args:
        type: array
        items: {type: string}
        default: []
        description: "extra options of tools/bench_contact.py (its --help)"
    additionalProperties: false
  dt_convergence:
    # the time-step convergence study (config/studies/dt_convergence.yaml, workflow/rules/dt_convergence.smk):
    # every packing of `sizes` x `seeds` sheared with every case of `cases` at each factor x block_sizes.<size>.dt
    type: object
    properties:
      factors:
        type: array
        items: {$ref: "#/definitions/positive"}
        minItems: 2
        uniqueItems: true
        default: [1.0, 0.5]
        description: "shear time steps as factors of the size's dt; the first is the campaign's (1), the others are compared with it"
    additionalProperties: false
  results:
    type: string
    default: results
    description: root folder of every output (a study sets its own, config/studies/; a study variant runs in <results>/<variant>/)
  resources:
    type: object
    required: [default]
    propertyNames: {enum: [default, engine, templates, pack, shear, run_tables, aggregate, figures, metrics, report]}
    additionalProperties:
      type: object
      properties:
        runtime: {type: integer, minimum: 1}
        mem_mb: {type: integer, minimum: 100}
      additionalProperties: false
    properties:
      default:
        type: object
        required: [runtime, mem_mb]
required: [friction_cases, block_sizes, cases, sizes, seeds, box, loading, material, numerics, analysis, engine, resources]
additionalProperties: false
