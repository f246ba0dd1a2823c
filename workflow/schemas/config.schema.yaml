# JSON schema of config/config.yaml. Every key: type, default, description, units.
# All physical quantities are non-dimensional (eq. 14 of the paper), units "1".
# To add a key: add it under the right `properties` (with type/default/description/units);
# unknown keys are rejected (additionalProperties: false) so typos fail before any solve.
$schema: "https://json-schema.org/draft/2020-12/schema"
title: membrane-contact pipeline configuration
type: object
additionalProperties: false
required: [figures]
properties:
  defaults:
    description: physical defaults, used by every panel that does not set them
    type: object
    additionalProperties: false
    default: {}
    properties:
      k:
        description: substrate stiffness K Rf^2/(C1 h)
        units: "1"
        type: number
        minimum: 0
        default: 50
      l:
        description: substrate height L/Rf above the clamped edge
        units: "1"
        type: number
        exclusiveMinimum: 0
        default: 0.5
  solver:
    description: numerical settings (membrane_contact.Settings; keys it does not accept are passed on to the run functions in params; the old keys tol and max_iter stop with a message naming their successors)
    type: object
    additionalProperties: false
    default: {}
    properties:
      method:
        description: "fast: Newton-Broyden shooting on the edge conditions; paper: the nested bisection of secs. 3.1-3.3 (free, frictionless and locked-zone states)"
        units: "-"
        type: string
        enum: [fast, paper]
        default: fast
      n:
        description: "intervals of the uniform material grid on [0, 1/beta] (RK4 steps, output grid); at most 10000: a run stores (states x (n + 1)) arrays, ~0.8 GB per run at the bounds of n and path_step"
        units: "1"
        type: integer
        minimum: 4
        maximum: 10000
        default: 100
      residual_tol:
        description: "fast method: a state is converged when the max-norm of its edge residual (rho(1/beta) - 1, eta(1/beta), and eta(x*) - l for adhesive inflation) is below this (was solver.tol)"
        units: "1"
        type: number
        exclusiveMinimum: 0
        default: 1.0e-12
      bracket_rtol:
        description: "paper method: a bisection stops when its bracket is narrower than this relative to its unknown (|x|; locked-zone unknowns, which may pass through 0: max(1, |x|)) (was solver.tol)"
        units: "1"
        type: number
        exclusiveMinimum: 0
        default: 1.0e-12
      pressure_rtol:
        description: "paper method: a state is on a listed pressure p when |p_state - p| <= pressure_rtol p (the bisection on t0 or x* that lands on it) (was solver.tol)"
        units: "1"
        type: number
        exclusiveMinimum: 0
        default: 1.0e-12
      x0_frac:
        description: pole start x0 = x0_frac / (beta n), as a fraction of the first grid cell
        units: "1"
        type: number
        exclusiveMinimum: 0
        maximum: 0.5
        default: 0.01
      newton_max_iter:
        description: "fast method: Newton-Broyden iterations per state (was solver.max_iter)"
        units: "1"
        type: integer
        minimum: 1
        maximum: 1000
        default: 40
      max_halvings:
        description: "paper method: cap on the halvings of one bisection, at each level of the nesting (was 4 * solver.max_iter)"
        units: "1"
        type: integer
        minimum: 1
        maximum: 4000
        default: 160
      lock_points:
        description: "adhesive contact: nodes of the backward stencil of the locked map's slope = order of the history scheme in the edge advance (1 = one strip locked per step, first order)"
        units: "1"
        type: integer
        minimum: 1
        maximum: 4
        default: 4
      path_step:
        description: largest continuation step of free/frictionless paths in the scaled plane (t0/l, p/p_end); sets how densely a path is sampled (material-point paths, Fig 7b)
        units: "1"
        type: number
        minimum: 0.002
        maximum: 0.2
        default: 0.02
  targets:
    description: the figures `snakemake` (rule all) builds; names of entries of `figures`
    units: "-"
    type: array
    items: {type: string, pattern: "^fig[0-9]{2}$"}
    default: [fig01, fig02, fig03, fig04, fig05, fig06, fig07, fig08, fig09, fig10, fig11, fig12]
  figures:
    description: one entry per figure of the paper, keyed figNN
    type: object
    propertyNames: {pattern: "^fig[0-9]{2}$"}
    additionalProperties: {$ref: "#/$defs/figure"}
  studies:
    description: "parameter studies beyond the paper (membrane_contact.studies), keyed by name; built by `snakemake studies`, not by `all`"
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_-]*$"}
    additionalProperties: {$ref: "#/$defs/study"}
  fits:
    description: "fits of measured data to the model (membrane_contact.fits), keyed by name; built by `snakemake fits`, not by `all`: results/fits/<name>.nc/.pdf/.png, <name>_corner.pdf/.png, <name>.md"
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_-]*$"}
    additionalProperties: {$ref: "#/$defs/fit"}

$defs:
  # ---- fits (membrane_contact.fits; SI units throughout)
  fit_parameter:
    description: "a physical constant: a number (fixed) or {min, max, start} (free; searched in log for C1, K, w)"
    anyOf:
      - type: number
      - type: object
        additionalProperties: false
        required: [min, max]
        properties:
          min: {description: lower bound of the search, units: "SI (of the parameter)", type: number}
          max: {description: upper bound of the search (finite), units: "SI (of the parameter)", type: number}
          start: {description: "start of the search (default: geometric mean of the bounds for C1, K, w; else their midpoint)", units: "SI (of the parameter)", type: number}
  fit:
    type: object
    additionalProperties: false
    required: [data, geometry, parameters]
    properties:
      description: {description: what the fit is, units: "-", type: string}
      data:
        description: "CSV data file (relative to the working directory): comment lines '# key: value', a header naming each column with its unit (stage, pressure_Pa, pole_height_m, contact_radius_m, optional sigma_pole_height_m, sigma_contact_radius_m, sigma_pressure_Pa; units Pa|kPa|MPa|mbar, m|mm|um), rows stage = inflation | deflation | detachment (membrane_contact.fits.data)"
        units: "-"
        type: string
      geometry:
        description: the known geometry
        type: object
        additionalProperties: false
        required: [Rf, h, gap]
        properties:
          Rf: {description: "clamp radius Rf (the stretched radius)", units: m, type: number, exclusiveMinimum: 0}
          h: {description: "unstretched thickness h", units: m, type: number, exclusiveMinimum: 0}
          gap: {description: "gap L: substrate height above the clamp plane", units: m, type: number, exclusiveMinimum: 0}
      contact:
        description: "contact model of the forward runs; deflation and detachment rows need adhesive"
        units: "-"
        type: string
        enum: [none, frictionless, adhesive]
        default: frictionless
      parameters:
        description: "C1 [Pa], alpha [1] (C2/C1), beta [1] (Rf/R0, >= 1), K [Pa/m] (Winkler stiffness, .inf: rigid), w [J/m^2] (work of adhesion; needs a detachment row); each fixed (a number) or free ({min, max, start})"
        type: object
        additionalProperties: false
        required: [C1, alpha, beta, K]
        properties:
          C1: {$ref: "#/$defs/fit_parameter", units: Pa}
          alpha: {$ref: "#/$defs/fit_parameter", units: "1"}
          beta: {$ref: "#/$defs/fit_parameter", units: "1"}
          K: {$ref: "#/$defs/fit_parameter", units: Pa/m}
          w: {$ref: "#/$defs/fit_parameter", units: J/m^2}
      noise:
        description: "given: every measured value has its sigma_* column; estimate: one unknown sigma per measured quantity (pole height, contact radius), profiled out. The detachment pressure always needs sigma_pressure_Pa"
        units: "-"
        type: string
        enum: [given, estimate]
        default: estimate
      solver:
        description: grids of the forward model
        type: object
        additionalProperties: false
        default: {}
        properties:
          n: {description: "grid of the fit's solves (Settings.n); checked against n_check at the best fit", units: "1", type: integer, minimum: 10, maximum: 2000, default: 40}
          n_check: {description: "grid of the check of the best fit (its difference is reported in units of sigma)", units: "1", type: integer, minimum: 10, maximum: 4000, default: 160}
          n_extent: {description: "contact extents per peel sweep of the detachment model", units: "1", type: integer, minimum: 4, maximum: 200, default: 12}
      samples:
        description: "importance draws of the posterior (corner plot, curve band); 0: none"
        units: "1"
        type: integer
        minimum: 0
        maximum: 5000
        default: 60
      curve_points:
        description: "pressures of the plotted inflation curve (half as many for deflation)"
        units: "1"
        type: integer
        minimum: 4
        maximum: 200
        default: 30
  # ---- parameter studies
  sweep_values:
    description: "the values of one swept parameter: a list, or {start, stop, num, scale}"
    anyOf:
      - type: array
        minItems: 1
        maxItems: 200
        items: {type: number}
      - type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start: {description: first value, units: "1", type: number}
          stop: {description: last value (included), units: "1", type: number}
          num: {description: number of values, units: "1", type: integer, minimum: 1, maximum: 200}
          scale: {description: spacing, units: "-", type: string, enum: [linear, log], default: linear}
  study_pressure: &study_pressure
    description: "a pressure: absolute, or a multiple of each point's contact-onset pressure with relative_to: onset"
    units: "1"
    type: number
    exclusiveMinimum: 0
  quantity:
    type: object
    required: [name]
    additionalProperties: false
    properties:
      name:
        description: "quantity of interest (membrane_contact.studies.QUANTITIES): onset | indentation | pulloff | detachment"
        units: "-"
        type: string
        enum: [onset, indentation, pulloff, detachment]
      relative_to:
        description: "pressures of this quantity are absolute or multiples of the onset pressure"
        units: "-"
        type: string
        enum: [absolute, onset]
        default: absolute
      p: {<<: *study_pressure, description: "indentation: the pressure; pulloff: the deflation pressure of the peel sweep"}
      p_inflate: {<<: *study_pressure, description: "pulloff, detachment: pressure of the adhesive inflation the deflation starts from"}
      contacts:
        description: "indentation: contact models"
        units: "-"
        type: array
        minItems: 1
        items: {type: string, enum: [frictionless, adhesive]}
      w:
        description: "detachment: work of adhesion w / (C1 h)"
        units: "1"
        type: number
        exclusiveMinimum: 0
      pressures:
        description: "detachment: deflation pressures on which min G is tabulated before the crossing is refined"
        $ref: "#/$defs/sweep_values"
      n_extent:
        description: "pulloff, detachment: contact extents per peel sweep"
        units: "1"
        type: integer
        minimum: 4
        maximum: 1000
        default: 16
  study:
    type: object
    additionalProperties: false
    required: [sweep, quantities]
    properties:
      description: {description: what the study asks, units: "-", type: string}
      sweep:
        description: "swept parameters (any of alpha, beta, k, l; k may include .inf) and their values"
        type: object
        minProperties: 1
        additionalProperties: false
        properties:
          alpha: {$ref: "#/$defs/sweep_values"}
          beta: {$ref: "#/$defs/sweep_values"}
          k: {$ref: "#/$defs/sweep_values"}
          l: {$ref: "#/$defs/sweep_values"}
      fixed:
        description: "values of the parameters not swept (default: alpha 0.1, beta 1, and defaults.k, defaults.l)"
        type: object
        additionalProperties: false
        default: {}
        properties:
          alpha: {description: Mooney-Rivlin ratio, units: "1", type: number, minimum: 0}
          beta: {description: pre-stretch, units: "1", type: number, minimum: 1}
          k: {description: substrate stiffness (.inf rigid), units: "1", type: number, minimum: 0}
          l: {description: substrate height, units: "1", type: number, exclusiveMinimum: 0}
      quantities:
        description: quantities of interest at every point
        type: array
        minItems: 1
        items: {$ref: "#/$defs/quantity"}
      path_step:
        description: "continuation step of the study's paths (as solver.path_step); a study needs only end states, each still solved to the solver's tolerance"
        units: "1"
        type: number
        minimum: 0.002
        maximum: 0.2
        default: 0.1
      chunk_size:
        description: "about this many points per job (content-defined chunks: extending a sweep reruns only the chunks of the new points)"
        units: "1"
        type: integer
        minimum: 1
        maximum: 10000
        default: 25
  figure:
    type: object
    additionalProperties: false
    required: [caption, panels]
    properties:
      paper_figure:
        description: figure number in the paper
        units: "-"
        type: integer
        minimum: 1
      caption:
        description: what is plotted, with parameters (for the report)
        units: "-"
        type: string
      panels:
        description: panels keyed by letter; each panel (or each of its curves) is one run
        type: object
        propertyNames: {pattern: "^[a-z]{1,2}$"}
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/panel"}

  # physical keys shared by a panel and a curve (a curve overrides its panel)
  physics: &physics
    alpha:
      description: Mooney-Rivlin ratio C2/C1 (0 neo-Hookean)
      units: "1"
      type: number
      minimum: 0
    beta:
      description: pre-stretch Rf/R0 (1 none)
      units: "1"
      type: number
      minimum: 1
    k:
      description: substrate stiffness (overrides defaults.k)
      units: "1"
      type: number
      minimum: 0
    l:
      description: substrate height (overrides defaults.l)
      units: "1"
      type: number
      exclusiveMinimum: 0
    contact:
      description: "contact model: none (free membrane), frictionless (sec. 3.1), adhesive (no-slip, secs. 3.2-3.3)"
      units: "-"
      type: string
      enum: [none, frictionless, adhesive]

  panel:
    type: object
    additionalProperties: false
    required: [stage, pressures]
    properties:
      <<: *physics
      stage:
        description: "load path: inflation from flat; deflation from the adhesive inflation state at p_start; peel on deflation from the adhesive inflation state at p_inflate"
        units: "-"
        type: string
        enum: [inflation, deflation, peel]
      pressures:
        description: pressures p = P Rf/(C1 h) whose states are listed (plotted); may be empty with p_end
        units: "1"
        type: array
        maxItems: 200
        items: {type: number, minimum: 0}
      p_end:
        description: "inflation only: end of the path (default: the largest listed pressure)"
        units: "1"
        type: number
        exclusiveMinimum: 0
      p_start:
        description: "deflation only: pressure of the adhesive inflation state the deflation starts from"
        units: "1"
        type: number
        exclusiveMinimum: 0
      peel_dx:
        description: "deflation only: also store, at each listed pressure, the state peeled by this material length at the contact edge (a computed peel pair, Fig 2)"
        units: "1"
        type: number
        exclusiveMinimum: 0
      p_inflate:
        description: "peel only: pressure of the adhesive inflation end state whose locked zone is peeled"
        units: "1"
        type: number
        exclusiveMinimum: 0
      n_extent:
        description: "peel only: number of contact extents x* per pressure at which G is evaluated"
        units: "1"
        type: integer
        minimum: 2
        maximum: 1000
        default: 40
      xlim:
        description: plot range of the horizontal axis (plotting only; default as printed in the paper)
        units: "1"
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
      ylim:
        description: plot range of the vertical axis (plotting only; default as printed in the paper)
        units: "1"
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
      curves:
        description: several runs in one panel (fig06); each curve overrides the panel's physical keys
        type: array
        minItems: 1
        items: {$ref: "#/$defs/curve"}

  curve:
    type: object
    additionalProperties: false
    required: [name]
    properties:
      <<: *physics
      name:
        description: curve name, part of the run name <figure><panel>_<name>
        units: "-"
        type: string
        pattern: "^[A-Za-z0-9]+(_[A-Za-z0-9]+)*$"
      label:
        description: legend label (default derived from beta and contact)
        units: "-"
        type: string
