$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  Configuration of the handrim workflow. Each stage has its own section; every key has a
  description and a default, so an empty section reproduces the thesis's set-up.
type: object
additionalProperties: false
properties:
  subjects:
    description: Subject identifiers; each is a folder under raw_data_dir.
    type: array
    items: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
    minItems: 1
    default: [wcB003]
  raw_data_dir:
    description: Folder holding the raw lab files (one sub-folder per subject, plus literature/).
    type: string
    default: raw_data
  results_dir:
    description: Folder where every stage writes its results (generated, git-ignored).
    type: string
    default: results
  torque:
    description: Stage `torque` — maximal data sets and torque-generator fits (SPEC §2).
    type: object
    default: {}
    additionalProperties: false
    properties:
      isokinetic_window_fraction:
        description: Keep isokinetic samples whose |velocity| is at least this fraction of the set velocity.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.70
      isometric_plateau_fraction:
        description: Isometric plateau = longest run of samples within this fraction of the effort's peak.
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.90
      torque_velocity:
        description: Yeadon 7-parameter torque–velocity fit (SPEC §2.3), one per joint action.
        type: object
        default: {}
        additionalProperties: false
        properties:
          above_curve_weight:
            description: >-
              Weight of the squared residual of a maximal point lying above the fitted curve (points
              below weigh 1): an asymmetric least squares (expectile) that pushes most points under
              the curve, as the thesis and Forrester et al. (2011) did. 1 gives ordinary least squares.
            type: number
            minimum: 1
            default: 10.0
          k:
            description: Ratio of eccentric to concentric slope at zero velocity (fixed; Yeadon et al. 2006).
            type: number
            exclusiveMinimum: 0
            default: 4.3
          tmax_ratio:
            description: Eccentric plateau Tmax / T0, tied during the fit (thesis 1.4).
            type: number
            exclusiveMinimum: 1
            default: 1.4
          t0_bounds_relative:
            description: Bounds of T0 as multiples of its start value (maximal data interpolated at 0).
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.5, 2.0]
          bounds:
            description: >-
              [lower, upper] bounds of the other free parameters (velocities in deg/s). Upper limits
              are those implied by Table A.1; keys left out keep their defaults.
            type: object
            default: {}
            additionalProperties: false
            properties:
              wmax_deg_s:
                description: Concentric velocity of zero torque.
                type: array
                items: {type: number}
                minItems: 2
                maxItems: 2
                default: [400.0, 2000.0]
              wc_deg_s:
                description: Hill hyperbola asymptote parameter.
                type: array
                items: {type: number}
                minItems: 2
                maxItems: 2
                default: [30.0, 750.0]
              amin:
                description: Lowest differential activation (eccentric).
                type: array
                items: {type: number}
                minItems: 2
                maxItems: 2
                default: [0.5, 0.99]
              wr_deg_s:
                description: Width of the activation ramp.
                type: array
                items: {type: number}
                minItems: 2
                maxItems: 2
                default: [10.0, 90.0]
              w1_deg_s:
                description: Velocity at the activation ramp's inflection.
                type: array
                items: {type: number}
                minItems: 2
                maxItems: 2
                default: [-90.0, 90.0]
      polynomial_degree:
        description: Degree of the torque–angle polynomial per joint and action (SPEC §2.4).
        type: object
        default: {}
        additionalProperties: false
        properties:
          shoulder:
            description: Shoulder flexor (quartic in the thesis) and extensor (quadratic).
            type: object
            additionalProperties: false
            properties:
              flexor: {type: integer, minimum: 1, maximum: 6, default: 4, description: Degree for the flexor.}
              extensor: {type: integer, minimum: 1, maximum: 6, default: 2, description: Degree for the extensor.}
            default: {flexor: 4, extensor: 2}
          elbow:
            description: Elbow flexor and extensor (quadratic).
            type: object
            additionalProperties: false
            properties:
              flexor: {type: integer, minimum: 1, maximum: 6, default: 2, description: Degree for the flexor.}
              extensor: {type: integer, minimum: 1, maximum: 6, default: 2, description: Degree for the extensor.}
            default: {flexor: 2, extensor: 2}
      passive:
        description: Yamaguchi passive-torque fit of the elbow points (SPEC §2.5).
        type: object
        default: {}
        additionalProperties: false
        properties:
          damping_nm_s_rad:
            description: Damping c, fixed (Yamaguchi's 0.1 N·m·s/rad).
            type: number
            minimum: 0
            default: 0.1
          elbow_breakpoints_rad:
            description: >-
              theta1, theta2 of the elbow (rad), fixed at the range-of-motion limits because they
              trade off exactly against k1 and k3; default the thesis's Table 4.1 values.
            type: array
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: [-0.198, 2.79]
      generic_torque_velocity:
        description: >-
          Overrides of raw_data/literature/torque_velocity_generic.csv for the generic torso/wrist
          scaling (SPEC §2.6), per joint; empty = take the literature file.
        type: object
        default: {}
        additionalProperties: false
        properties:
          torso:
            description: Torso flexor and extensor (all four constants); null = literature file.
            type: [object, "null"]
            default: null
            additionalProperties: false
            required: [wmax_rad_s, gamma, tau_r, S]
            properties:
              wmax_rad_s: {type: number, exclusiveMinimum: 0, description: Concentric velocity of zero torque (rad/s).}
              gamma: {type: number, exclusiveMinimum: 0, description: Curvature (1/A_f).}
              tau_r: {type: number, exclusiveMinimum: 1, description: Eccentric asymptote (max eccentric / isometric).}
              S: {type: number, exclusiveMinimum: 0, description: Eccentric/concentric slope ratio at zero velocity.}
          wrist:
            description: Wrist flexor and extensor (all four constants); null = literature file.
            type: [object, "null"]
            default: null
            additionalProperties: false
            required: [wmax_rad_s, gamma, tau_r, S]
            properties:
              wmax_rad_s: {type: number, exclusiveMinimum: 0, description: Concentric velocity of zero torque (rad/s).}
              gamma: {type: number, exclusiveMinimum: 0, description: Curvature (1/A_f).}
              tau_r: {type: number, exclusiveMinimum: 1, description: Eccentric asymptote (max eccentric / isometric).}
              S: {type: number, exclusiveMinimum: 0, description: Eccentric/concentric slope ratio at zero velocity.}
required: [subjects]
