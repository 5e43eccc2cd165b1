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
    description: Stage `torque` — maximal data sets and torque-generator fits (docs/method.md §3).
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
        description: Yeadon 7-parameter torque–velocity fit (docs/method.md §3.3), one per joint action.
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
        description: Degree of the torque–angle polynomial per joint and action (docs/method.md §3.4).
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
        description: Yamaguchi passive-torque fit of the elbow points (docs/method.md §3.5).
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
          scaling (docs/method.md §3.6), per joint; empty = take the literature file.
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
  bsip:
    description: >-
      Stage `bsip` — passive prescribed-motion run of the equivalent 3D model, its sagittal
      projection and the two-step identification of the 2D upper-arm and forearm parameters
      (docs/method.md §6). An empty section reproduces the stage as documented in handrim.bsip.
    type: object
    default: {}
    additionalProperties: false
    properties:
      simulation:
        description: Passive prescribed-motion run (camber 0°, Table B.3 torso and wheel motion).
        type: object
        default: {}
        additionalProperties: false
        properties:
          duration_s:
            description: Simulated time (s); Table B.3 describes a 0.5 s push.
            type: number
            exclusiveMinimum: 0
            default: 0.5
          sample_interval_s:
            description: Output sample interval (s) of the simulation, i.e. of the identification data.
            type: number
            exclusiveMinimum: 0
            default: 0.002
      kinematic:
        description: >-
          Step 1, L_UA and L_FA: min Σ_t [Σ_j (Δq_j / angle_scale)² + |Δp_wrist|² / position_scale²] over
          the two lengths and a free chain trajectory.
        type: object
        default: {}
        additionalProperties: false
        properties:
          length_bounds_m:
            description: "[lower, upper] bounds of both lengths (m); docs/method.md §6.2: 0–1.5 m."
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.0, 1.5]
          angle_scale_deg:
            description: Joint-angle mismatch that counts as much as position_scale_m of wrist mismatch (deg).
            type: number
            exclusiveMinimum: 0
            default: 1.0
          position_scale_m:
            description: Wrist-position mismatch that counts as much as angle_scale_deg of joint-angle mismatch (m).
            type: number
            exclusiveMinimum: 0
            default: 0.01
          weight_study_position_scales_m:
            description: Position scales (m) of the report's weight study (how the lengths move with the weights).
            type: array
            items: {type: number, exclusiveMinimum: 0}
            default: [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.2]
      kinetic:
        description: >-
          Step 2, COM, mass and inertia of upper arm and forearm from the wrist force (shoulder and elbow
          passive): bounded least squares with a Gaussian prior centred on the 3D values.
        type: object
        default: {}
        additionalProperties: false
        properties:
          com_bounds_m:
            description: "[lower, upper] bounds of both COM distances from the proximal joint (m); docs/method.md §6.2: 0–1.5."
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.0, 1.5]
          mass_bounds_kg:
            description: "[lower, upper] bounds of both masses (kg); docs/method.md §6.2: 0–10."
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.0, 10.0]
          inertia_bounds_kgm2:
            description: "[lower, upper] bounds of the inertias about the COM (kg·m²); docs/method.md §6.2: upper arm 0–1, forearm 0–0.4."
            type: object
            default: {}
            additionalProperties: false
            properties:
              upper_arm:
                description: Upper-arm inertia bounds.
                type: array
                items: {type: number, minimum: 0}
                minItems: 2
                maxItems: 2
                default: [0.0, 1.0]
              forearm:
                description: Forearm inertia bounds.
                type: array
                items: {type: number, minimum: 0}
                minItems: 2
                maxItems: 2
                default: [0.0, 0.4]
          prior_relative_sd:
            description: >-
              Prior standard deviations as fractions of the 3D values, per kind of moment-form parameter
              (m, m·c, I_o = I + m c²). They decide the directions the wrist force does not determine.
            type: object
            default: {}
            additionalProperties: false
            properties:
              mass:
                description: Segment masses (measured; a projection cannot change a mass).
                type: number
                exclusiveMinimum: 0
                default: 0.05
              first_moment:
                description: First moments m·c about the proximal joint.
                type: number
                exclusiveMinimum: 0
                default: 1.0
              inertia:
                description: Second moments I_o about the proximal joint.
                type: number
                exclusiveMinimum: 0
                default: 1.0
          rank_tolerance:
            description: Singular values of the scaled design matrix below this fraction of the largest count as zero.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-8
      uncertainty:
        description: Moving-block bootstrap over time (both steps rerun) plus prior draws along undetermined directions.
        type: object
        default: {}
        additionalProperties: false
        properties:
          bootstrap_replicates:
            description: Number of bootstrap replicates.
            type: integer
            minimum: 10
            default: 200
          block_length_s:
            description: Length of the resampled time blocks (s).
            type: number
            exclusiveMinimum: 0
            default: 0.05
          seed:
            description: Seed of the bootstrap's random generator (results are reproducible bit for bit).
            type: integer
            minimum: 0
            default: 20180503
          confidence:
            description: Level of the reported percentile confidence intervals.
            type: number
            exclusiveMinimum: 0
            exclusiveMaximum: 1
            default: 0.95
      sensitivity:
        description: Rerun of the identification with the lateral wheel-plane offset and the torso length changed by ±δ.
        type: object
        default: {}
        additionalProperties: false
        properties:
          enabled:
            description: Run the sensitivity study (four extra simulations and identifications).
            type: boolean
            default: true
          lateral_offset_delta_m:
            description: Change δ of the lateral offset of the wheel plane from the shoulder (m).
            type: number
            exclusiveMinimum: 0
            default: 0.02
          torso_length_delta_m:
            description: Change δ of the torso length, hip to shoulder (m).
            type: number
            exclusiveMinimum: 0
            default: 0.02
      plausibility:
        description: >-
          Check of every segment of bsip_3d.csv (length, COM/L, mass/body mass, radii of gyration/L)
          against de Leva, P. (1996), Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters,
          J. Biomech. 29(9):1223-1230, Table 4 (erratum E11). Values outside the band are flagged as
          warnings (PDF, summary.json `plausibility`, log); the stage runs on the file's values. Also
          reruns the identification with the upper arm's inertias from de Leva (plausible_variant.csv).
        type: object
        default: {}
        additionalProperties: false
        properties:
          relative_margin:
            description: >-
              Plausible band = [min, max] of de Leva's values for the subject's sex (both sexes when not
              known) times (1 - margin) and (1 + margin). De Leva gives sample means without standard
              deviations; 0.2 is wider than most of his women-men differences of arm quantities and
              catches gross errors (E11's upper-arm radius of gyration is 8 times too small).
            type: number
            minimum: 0
            exclusiveMaximum: 1
            default: 0.2
          variant_enabled:
            description: >-
              Rerun the 3D simulation and both identification steps with the upper arm's inertias
              m (r L)² from de Leva's transverse and longitudinal radii (shown beside the Table B.1 run).
            type: boolean
            default: true
          variant_bootstrap_replicates:
            description: Bootstrap replicates of that rerun; null = the same as uncertainty.bootstrap_replicates.
            type: [integer, "null"]
            minimum: 10
            default: null
  invdyn:
    description: >-
      Stage `invdyn` — inverse-dynamics validation of the 2D projected model against the subject's
      reference 3D push (docs/method.md §7, thesis §3.3); also writes push_2d.csv for stage predictive. An
      empty section reproduces the stage as documented in handrim.invdyn.
    type: object
    default: {}
    additionalProperties: false
    properties:
      threshold_n:
        description: Push phase = the run of samples whose resultant hand force exceeds this (N; the thesis used 15 N).
        type: number
        exclusiveMinimum: 0
        default: 15.0
      filter_order:
        description: >-
          Order of the zero-lag Butterworth low-pass as a whole (forward + backward passes of a filter
          of half this order; the design frequency is corrected so the whole filter is -3 dB at the
          cut-off). The thesis used a zero-lag 4th-order filter.
        type: integer
        minimum: 2
        multipleOf: 2
        default: 4
      torque_cutoff_hz:
        description: Cut-off (Hz) of the filter applied alike to the 2D joint torques and to the lab's reference torques (the thesis does not state its value).
        type: number
        exclusiveMinimum: 0
        default: 8.0
      kinematics_cutoff_hz:
        description: Cut-off (Hz) of the same filter applied to the 3D joint angles before projection and differentiation; null = no smoothing (not usable with measured data).
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 8.0
      force_cutoff_hz:
        description: Cut-off (Hz) applied to the handrim forces and moments at their own rate before resampling onto the kinematic samples; null = none. Push detection always uses the raw resultant.
        type: [number, "null"]
        exclusiveMinimum: 0
        default: 20.0
      hand_moment:
        description: Include the grip's free moment (hub moment minus the moment of the hand force about the hub) in the 2D inverse dynamics; false = force only, as in the thesis.
        type: boolean
        default: true
      push_2d_rate_hz:
        description: Sample rate (Hz) of push_2d.csv's uniform grid from push start to push end; null = the kinematics rate.
        type: [number, "null"]
        exclusiveMinimum: 0
        default: null
  predictive:
    description: >-
      Stage `predictive` — direct-collocation optimal control of the first push (docs/method.md §8). Shared
      formulation and numerics, two scenario families (submaximal = thesis §5.2, max_effort =
      thesis §5.3) and the scenarios themselves (Snakemake wildcard values). A scenario starts from
      its family's block plus the shared keys and applies its own keys on top (objective,
      actuators, bounds, mesh and limits are merged key by key).
    type: object
    default: {}
    additionalProperties: false
    properties:
      degree:
        description: Legendre–Gauss–Radau collocation points per mesh interval (3 = order-5 Radau IIA).
        type: integer
        minimum: 1
        maximum: 9
        default: 3
      mesh:
        description: Mesh refinement driven by per-interval re-integration error (see handrim.ocp.mesh).
        type: object
        default: {}
        additionalProperties: false
        properties:
          initial_intervals:
            description: Number of equal intervals of the first mesh.
            type: integer
            minimum: 2
            default: 20
          tolerance_rad:
            description: >-
              Per-interval target of the refinement: every interval's largest joint- and wheel-angle
              deviation from an independent re-integration across it (rad). Tightened automatically
              while a whole-horizon check of the verification fails (see handrim.predictive.solve).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-5
          speed_tolerance_rad_s:
            description: >-
              Per-interval target for the joint and wheel speeds (rad/s), beside tolerance_rad: the
              speeds carry the larger local errors of a near bang-bang push, so refining on angles alone
              left 2.5e-3 rad/s per interval (neutral seat).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-3
          max_intervals:
            description: Mesh budget — refinement never exceeds this many intervals.
            type: integer
            minimum: 2
            default: 160
          max_rounds:
            description: >-
              Maximum number of solve/estimate/refine rounds (the maximum-effort seats needed up to 8 to
              pass the whole-horizon checks: each tightening of the tolerances costs about two rounds).
            type: integer
            minimum: 1
            default: 10
          max_split:
            description: An interval is cut into at most this many pieces per round.
            type: integer
            minimum: 2
            default: 4
      solver:
        description: IPOPT settings (exact Hessian, MUMPS); keys other than those listed are passed to IPOPT unchanged.
        type: object
        default: {}
        additionalProperties: true
        properties:
          tol:
            description: IPOPT convergence tolerance (scaled NLP).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-8
          constr_viol_tol:
            description: IPOPT constraint-violation tolerance (scaled constraints; the closure is scaled by 1 cm).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-10
          max_iter:
            description: IPOPT iteration limit per solve.
            type: integer
            minimum: 1
            default: 1000
          max_wall_time:
            description: >-
              IPOPT wall-time limit per solve (s); null = none. Off by default so that success does not
              depend on the machine's speed: the iteration limit (max_iter) bounds every solve instead. A
              solve that hits this limit is reported as time_limit.
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          mu_strategy:
            description: >-
              IPOPT barrier-parameter update (adaptive or monotone) of cold solves; monotone avoids the
              adaptive update's occasional very expensive iterations (measurements: docs/method.md §8.2.1).
            type: string
            enum: [adaptive, monotone]
            default: monotone
          warm_mu_strategy:
            description: >-
              Barrier-parameter update of warm-started solves (seat re-solves, the time-weight check,
              mesh-refinement rounds); null = mu_strategy (measurements: docs/method.md §8.2.1).
            enum: [adaptive, monotone, null]
            default: adaptive
          warm_mu_init:
            description: Initial barrier parameter of warm-started solves (see warm_mu_strategy).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-4
          warm_bound_push:
            description: IPOPT's warm_start_bound_push, _bound_frac, _slack_bound_push, _slack_bound_frac and _mult_bound_push of warm-started solves.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-4
          refine_mu_init:
            description: >-
              Initial barrier parameter of the re-solve after a mesh refinement, which starts from the
              previous round's primal and dual values carried onto the finer mesh (already optimal up to
              the change of discretisation); other settings as warm solves (measurements: docs/method.md §8.2.1).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-9
          refine_bound_push:
            description: The warm-start bound pushes (as warm_bound_push) of the re-solve after a mesh refinement.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-9
          refine_ipopt:
            description: >-
              Further IPOPT options of the re-solve after a mesh refinement only, on top of warm_ipopt
              (e.g. to undo there a warm-start option that suits seat changes but not a start that is
              already optimal up to the change of discretisation; see sweep.solver).
            type: object
            default: {}
            additionalProperties: true
          barrier_tol_factor:
            description: IPOPT's barrier subproblem tolerance factor (IPOPT default 10); 100 = looser barrier subproblems, fewer iterations per barrier update.
            type: number
            exclusiveMinimum: 0
            default: 100
          warm_ipopt:
            description: >-
              Further IPOPT options of warm-started solves only: MUMPS's QAMD ordering without MUMPS's own
              scaling (the NLP is scaled already); not for cold solves (measurements: docs/method.md §8.2.1).
            type: object
            default: {mumps_pivot_order: 6, mumps_scaling: 0, mumps_permuting_scaling: 0}
            additionalProperties: true
          jit:
            description: >-
              Compile the per-interval NLP functions (constraints, Jacobian, cost gradient, Hessian of
              the Lagrangian) and the verification's re-integrated DAE with its derivatives to machine
              code with the system's C compiler instead of interpreting them (handrim.ocp.jit; speed-up measured in docs/method.md §8.2.1). auto = when a C compiler (gcc, cc or
              $CC) is found; true = always try; false = never. Without a compiler, or if compiling fails,
              the solve falls back to the interpreted functions (logged, not an error). Results are
              bit-identical either way (the generated code does the same floating-point operations in
              the same order; no fused multiply-adds). The compile is a one-off per machine and model,
              cached on disk (jit_cache_dir).
            enum: [auto, true, false]
            default: auto
          jit_cache_dir:
            description: >-
              Folder of the compiled libraries, keyed by a hash of the generated C code, compiler and
              flags (safe for concurrent jobs: compile to a temporary name, atomic rename); null =
              $HANDRIM_JIT_CACHE, else $XDG_CACHE_HOME/handrim/jit (~/.cache/handrim/jit).
            type: [string, "null"]
            default: null
      verification:
        description: >-
          Independent re-integration of every solution (CVODES, explicit index-1 dynamics) and the checks
          of `verified`: a solution is verified exactly when IPOPT returned Solve_Succeeded and every
          check below passed (each is written to summary.json's verification.checks with its value).
        type: object
        default: {}
        additionalProperties: false
        properties:
          interval_angle_deviation_rad:
            description: >-
              Largest joint- or wheel-angle deviation (rad) of a re-integration across each mesh interval
              from its start node: the local error, a bound on what the discretisation itself adds.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-5
          horizon_angle_deviation_rad:
            description: >-
              Largest joint- or wheel-angle deviation (rad) of the re-integration of the optimal controls
              from the initial state over the whole push: the motion the controls really produce. 1e-4
              rad = 0.006°, two orders below what motion capture resolves.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-4
          horizon_speed_deviation_rad_s:
            description: >-
              Largest joint or wheel speed deviation (rad/s) of the same whole-horizon re-integration; 1e-2
              rad/s = 0.6°/s, 3e-4 of the peak joint speeds of a maximal push.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-2
          closure_position_m:
            description: >-
              Largest loop-closure residual |Φ(q)| (m) at the solution's nodes and along both
              re-integrations (the hand stays on the rim to 10 nm).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-8
          closure_velocity_m_s:
            description: >-
              Largest velocity-level closure residual |J q̇| (m/s) at the nodes and along both
              re-integrations (the hand moves with the rim to 0.1 µm/s).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-7
          objective_quadrature_rel:
            description: >-
              Relative difference between the NLP's objective and the cost recomputed by quadrature along
              the re-integrations (the larger of the two): the optimum's value is what the controls
              achieve.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-4
          method:
            description: >-
              CVODES method of the re-integrations: adams (Adams–Moulton, functional iteration, no
              Jacobian; a call where it fails is repeated with BDF and counted in
              verification.integrator.fallbacks) or bdf (BDF with Newton iteration throughout). Same
              tolerances, same checks; adams is about 2.5× cheaper here (docs/method.md §8.5).
            enum: [adams, bdf]
            default: adams
          rtol:
            description: CVODES relative tolerance of the re-integrations (far below every check above).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-12
          atol:
            description: CVODES absolute tolerance (on the scaled states).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-12
          energy_rel_tol:
            description: Tolerance of the reported work-energy balance check (relative to the work done).
            type: number
            exclusiveMinimum: 0
            default: 1.0e-3
      objective:
        description: >-
          Cost weights: ∫ (torque_rate·uᵀu + hand_force·FᵀF + net_torque·Σ(τ/τiso)² + grip_moment·M²) dt
          + final_time·t_f, with u in N·m/s, F in N, M in N·m. The thesis used torque_rate 1 and hand_force 10
          (plus a final-time weight for maximum effort).
        type: object
        default: {}
        additionalProperties: false
        properties:
          torque_rate: {description: "Weight of the squared activation-torque rates", type: number, minimum: 0, default: 1.0}
          hand_force: {description: "Weight of the squared hand force (both components)", type: number, minimum: 0, default: 10.0}
          net_torque: {description: "Weight of the squared net joint torques normalised by the isometric maxima (off in the thesis)", type: number, minimum: 0, default: 0.0}
          grip_moment: {description: "Weight of the squared grip moment the rim transmits to the hand (optional penalty, off by default)", type: number, minimum: 0, default: 0.0}
          final_time: {description: "Weight (per second) of the push time; set in the max_effort family", type: number, minimum: 0, default: 0.0}
      actuators:
        description: Actuator model per joint — generators (fitted torque generators, docs/method.md §3.7) or ideal (bounded torque, no velocity/angle scaling, no passive torque).
        type: object
        default: {}
        additionalProperties: false
        properties:
          torso: {description: "Torso actuator model.", type: string, enum: [generators, ideal], default: generators}
          shoulder: {description: "Shoulder actuator model.", type: string, enum: [generators, ideal], default: generators}
          elbow: {description: "Elbow actuator model.", type: string, enum: [generators, ideal], default: generators}
          wrist: {description: "Wrist actuator model.", type: string, enum: [generators, ideal], default: generators}
      switch_width_nm:
        description: Width ε (N·m) of the smooth flexor/extensor blend s = ½(1 + tanh(τact/ε)).
        type: number
        exclusiveMinimum: 0
        default: 0.5
      floor_smoothing:
        description: Smoothing δ of the zero floors of τV and τA, smax(x) = ½(x + √(x² + δ²)).
        type: number
        exclusiveMinimum: 0
        default: 0.01
      strength_normalisation:
        description: >-
          Scale each torque generator's velocity factor τV so that its isometric strength at its optimal
          angle (the largest local maximum of its torque–angle curve) equals the measured isometric
          maximum (docs/method.md §3.7, handrim.predictive.actuators). Off = the thesis's τV = T(ω)/T0:
          with τact capped at the measured maximum the model's isometric strength there is that maximum
          × a(0) × τA(θopt), e.g. shoulder flexor 80.9 against 105.7 N·m measured for the reference
          subject (a(0) = 0.77), because Yeadon's curve at ω = 0 is a(0)·T0, not T0 (Yeadon, King &
          Wilson 2006).
        type: boolean
        default: false
      bounds:
        description: State and control bounds (Table 5.1 of the thesis). Activation-torque bounds default to the isometric maxima of params.json (wrist — the scenario's wrist_torque_nm).
        type: object
        default: {}
        additionalProperties: false
        properties:
          angle_deg:
            description: Joint-angle bounds [lower, upper] in degrees (the wheel's follow from the scenario's arc).
            type: object
            additionalProperties: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
            default: {torso: [0, 90], shoulder: [-90, 90], elbow: [0, 180]}
          joint_speed_deg_s:
            description: Bound on |q̇| of torso, shoulder and elbow (deg/s).
            type: number
            exclusiveMinimum: 0
            default: 3440
          wheel_speed_deg_s:
            description: Bound on the wheel's |q̇| (deg/s).
            type: number
            exclusiveMinimum: 0
            default: 10000
          torque_rate_nm_s:
            description: Bound on |τ̇act| per joint (N·m/s).
            type: object
            additionalProperties: {type: number, exclusiveMinimum: 0}
            default: {torso: 3200, shoulder: 3200, elbow: 1800, wrist: 1800}
          activation_nm:
            description: Optional overrides of the activation-torque bounds, joint → [lower, upper] N·m.
            type: object
            additionalProperties: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
            default: {}
      limits:
        description: Optional limits beyond the thesis formulation (off by default).
        type: object
        default: {}
        additionalProperties: false
        properties:
          normal_hand_force_n:
            description: Bound on |normal hand force| (N) at every collocation point; null = no bound.
            type: [number, "null"]
            default: null
          tangential_force_min_n:
            description: >-
              Release (credible family, docs/method.md §8.7): the tangential hand force F_t (positive =
              propulsive) may not fall below this (N) from tangential_force_from_fraction of the push on —
              the hand may not brake the wheel before it leaves the rim. A hand can only brake a handrim
              by gripping it against its motion; in measured pushes the braking (negative) torque sits in
              the recovery phase, after release (Vanlandewijck, Theisen & Daly 2001, Sports Med 31:339–367).
              0 = no braking; null = no bound (the thesis).
            type: [number, "null"]
            default: null
          tangential_force_from_fraction:
            description: >-
              Share of the push time after which tangential_force_min_n applies (0.1 = the last 90 %: a
              push from rest starts with the activations at zero, where the arm's weight alone sets the
              hand force).
            type: number
            minimum: 0
            exclusiveMaximum: 1
            default: 0.1
          grip_force_n:
            description: >-
              Grip (credible family): normal force N_g (N) with which the hand grips the rim. The hand may
              pull the rim outward (F_n > 0) by at most N_g, and friction carries the tangential force,
              |F_t| ≤ μ (N_g − F_n) (pressing towards the hub adds to the normal force). 500 N ≈ the
              maximal handgrip force of men aged 20–39 (Mathiowetz et al. 1985, Arch Phys Med Rehabil
              66:69–74: right hand 113–121 lb mean). null = no bound (the thesis).
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          grip_friction_coefficient:
            description: >-
              Static friction coefficient μ between hand and rim for the friction bound of grip_force_n.
              1.0: within the range measured for palmar skin on handle materials (O'Meara & Smith 2002,
              Ergonomics 45:717–731: 0.46 ± 0.04 soapy, 1.42 ± 0.16 wet, 1.72 ± 0.16 dry), below the dry
              mean since a rim is smooth metal. null = no friction bound.
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          grip_moment_nm:
            description: >-
              Bound on |grip moment| (N·m), the moment the rim's weld exerts on the hand (docs/method.md
              §5.4). Measured gripping moments on handrims average 2.4–3.0 N·m (± 1.0–1.5) in experienced
              users starting from rest (Wang, Koontz, Collinger & Boninger, RESNA 2006, SmartWheel); 10 N·m
              allows a maximal push several times the average. null = no bound (the thesis: 49–68 N·m at
              the maximum-effort seats).
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          joint_speed_within_wmax:
            description: >-
              Joint speeds (credible family): every joint's speed stays within its torque generator's
              concentric ωmax (params.json: Yeadon wmax of shoulder and elbow flexors and extensors, the
              generic curves' wmax of torso and wrist), where τV reaches zero (Yeadon, King & Wilson 2006,
              J Biomech 39:476–482): a joint faster than ωmax cannot produce torque. false = only
              bounds.joint_speed_deg_s (the thesis).
            type: boolean
            default: false
      scaling:
        description: Typical magnitudes used to scale the NLP to O(1) (objective, speed rad/s, acceleration rad/s², force N, dynamics residual N·m, closure m).
        type: object
        default: {}
        additionalProperties: {type: number, exclusiveMinimum: 0}
      time_weight_check_factor:
        description: Max-effort scenarios are re-solved (warm) with the final-time weight multiplied by this factor; the change in push time is reported (docs/method.md §8 asks for < 1 ms). 0 disables the check.
        type: number
        minimum: 0
        default: 10
      submaximal:
        description: Family of the thesis's simulations A and B (§5.2) — fixed push time and wheel arc.
        type: object
        default: {}
        additionalProperties: false
        properties:
          final_time_s: {description: "Fixed push time (s); null = the duration of the subject's recorded push (push_2d.csv).", type: [number, "null"], exclusiveMinimum: 0, default: null}
          torso_start_deg: {description: "Initial torso angle (deg); null = the subject's push-start posture (session.yaml push_start_posture_deg, else the first frame of the recorded push).", type: [number, "null"], default: null}
          wheel_start_deg: {description: "Initial wheel angle (deg); null = the subject's push-start posture.", type: [number, "null"], default: null}
          wheel_end_deg: {description: "Final wheel angle (deg), fixed; null = the last frame of the subject's recorded push.", type: [number, "null"], default: null}
          wheel_margin_deg: {description: "Wheel-angle bounds extend this far beyond the arc's start and end (deg; thesis Table 5.1: 0.5° beyond the end).", type: number, minimum: 0, default: 0.5}
          wrist_torque_nm: {description: "Default wrist activation bound ±(N·m).", type: number, exclusiveMinimum: 0, default: 40}
          compare_reference: {description: "Compare with the reference push (RMSDs) when it is available.", type: boolean, default: true}
          seat_offset_cm: {description: "Seat offset (dx, dy) from the subject's seat (cm).", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.0, 0.0]}
          initial_wheel_speed: {description: "Initial wheel speed: rest, reference (the reference push's) or rad/s.", type: [string, number], default: rest}
      max_effort:
        description: Family of the thesis's seat-position simulations (§5.3) — free push time with a time cost, an arc either side of top dead centre.
        type: object
        default: {}
        additionalProperties: false
        properties:
          final_time_bounds_s: {description: "Bounds of the free push time (s).", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.05, 1.0]}
          objective:
            description: Objective overrides of the family (the final-time weight).
            type: object
            additionalProperties: {type: number, minimum: 0}
            default: {final_time: 1.0e+9}
          torso_start_deg: {description: "Initial torso angle (deg).", type: number, default: 5.0}
          contact_start_deg: {description: "Hand contact at push start, degrees forward of top dead centre (negative = behind).", type: number, default: -10.0}
          contact_end_deg: {description: "Hand contact at push end, degrees forward of top dead centre.", type: number, default: 70.0}
          wheel_margin_deg: {description: "Wheel-angle bounds extend this far beyond the arc (deg).", type: number, minimum: 0, default: 0.5}
          final_torso_speed_max_rad_s: {description: "Bound on the final |torso speed| (rad/s).", type: [number, "null"], default: 1.0}
          shoulder_displacement_min_deg: {description: "Minimum shoulder-angle increase over the push (deg).", type: [number, "null"], default: 25.0}
          release_window_deg:
            description: >-
              Release (credible family): the push ends where the hand leaves the rim, anywhere between these
              contact angles (deg forward of top dead centre, [earliest, latest]) instead of at
              contact_end_deg; null = the arc's end is fixed (the thesis). Use with effort_cost
              time_per_arc: a plain time cost would pick the earliest release.
            type: [array, "null"]
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: null
          effort_cost:
            description: >-
              Mayer term of the maximum-effort cost: push_time = w_t·t_f (the thesis: minimum time over a
              fixed arc); time_per_arc = w_t·t_f·Δ_ref/Δ with Δ the arc pushed and Δ_ref the configured arc
              (contact_end_deg − contact_start_deg) — the reciprocal of the mean wheel speed, equal to the
              thesis's cost on the configured arc, and not degenerate when the release is free.
            type: string
            enum: [push_time, time_per_arc]
            default: push_time
          wrist_torque_nm: {description: "Wrist activation bound ±(N·m).", type: number, exclusiveMinimum: 0, default: 40}
          time_weight_homotopy: {description: "If the first cold solve does not converge within 150 iterations, it is redone as a continuation: cold with the final-time weight times these factors, then warm up to the full weight (reliable where a cold minimum-time start is erratic). Empty = no fallback.", type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}, default: [0.01]}
          compare_reference: {description: "Compare with the reference push (not meaningful for these arcs).", type: boolean, default: false}
          seat_offset_cm: {description: "Seat offset (dx, dy) from the subject's seat (cm).", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.0, 0.0]}
          initial_wheel_speed: {description: "Initial wheel speed: rest, reference (the reference push's) or rad/s.", type: [string, number], default: rest}
      scenarios:
        description: >-
          Scenario name (a Snakemake wildcard value) → settings; kind selects the family, other keys
          override it. The scenarios are written in workflow/config.yaml (none by default); a null
          entry removes a scenario, so a config file layered on top (e.g. the tests' quick config)
          can switch one off.
        type: object
        additionalProperties:
          type: [object, "null"]
          additionalProperties: false
          required: [kind]
          properties:
            kind: {description: "Scenario family.", type: string, enum: [submaximal, max_effort]}
            label: {description: "Label in plots and tables.", type: string}
            seat_offset_cm: {description: "Seat (hip) offset [dx, dy] from the session's hip position (cm).", type: array, items: {type: number}, minItems: 2, maxItems: 2}
            thesis_case: {description: "Thesis simulation this scenario corresponds to, for the comparison columns: A, B, Neutral, Y: -5, Y: -10, X: +10 or X: -10.", type: string}
            initial_wheel_speed: {description: "rest, reference (the reference push's initial wheel speed) or a number in rad/s.", type: [string, number]}
            wrist_torque_nm: {description: "Wrist activation bound ±(N·m).", type: number, exclusiveMinimum: 0}
            final_time_s: {description: "Fixed push time (submaximal); null = the recorded push's.", type: [number, "null"], exclusiveMinimum: 0}
            torso_start_deg: {description: "Initial torso angle (deg); null = the subject's (submaximal).", type: [number, "null"]}
            wheel_start_deg: {description: "Initial wheel angle (deg, submaximal); null = the subject's.", type: [number, "null"]}
            wheel_end_deg: {description: "Final wheel angle (deg, submaximal); null = the recorded push's.", type: [number, "null"]}
            wheel_margin_deg: {description: "Wheel-angle bounds beyond the arc (deg).", type: number, minimum: 0}
            contact_start_deg: {description: "Arc start about top dead centre (deg, max_effort).", type: number}
            contact_end_deg: {description: "Arc end about top dead centre (deg, max_effort).", type: number}
            compare_reference: {description: "Compare with the reference push.", type: boolean}
            objective: {description: "Objective-weight overrides.", type: object}
            actuators: {description: "Actuator-model overrides per joint.", type: object}
            bounds: {description: "Bound overrides.", type: object}
            limits: {description: "Optional-limit overrides.", type: object}
            mesh: {description: "Mesh overrides.", type: object}
            release_window_deg: {description: "Release window override (max_effort; see predictive.max_effort).", type: [array, "null"]}
            effort_cost: {description: "Maximum-effort Mayer term override.", type: string, enum: [push_time, time_per_arc]}
        default: {}
      strength_normalisation:
        description: >-
          see item 2(d) of issue 12: each generator's isometric strength at its optimal angle equals the
          measured isometric maximum (implemented on another branch; here only the switch, off).
        type: boolean
        default: false
      formulations:
        description: >-
          Formulation families (docs/method.md §8.7): name → overrides of the formulation keys (objective,
          actuators, bounds, limits, mesh, solver, verification, strength_normalisation, …, and
          submaximal / max_effort blocks), merged key by key like a scenario's overrides; the family's
          overrides apply first, then the scenario's. thesis = no overrides, Brown 2018 ch. 5 unchanged
          (results under results/{subject}/predictive/{scenario}/); every other family's results go to
          results/{subject}/predictive/{family}/{scenario}/. credible: release free within a window with
          no braking, grip force, friction and moment bounds, joint speeds within ωmax, strength normalised
          (each value's source in its key's description).
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            description: {description: "What the family changes (for reports).", type: string}
            objective: {description: "Objective-weight overrides.", type: object}
            actuators: {description: "Actuator-model overrides.", type: object}
            bounds: {description: "Bound overrides.", type: object}
            limits: {description: "Limit overrides (see predictive.limits).", type: object}
            mesh: {description: "Mesh overrides.", type: object}
            solver: {description: "Solver overrides.", type: object}
            verification: {description: "Verification overrides (the credible family keeps the defaults).", type: object}
            scaling: {description: "Scaling overrides.", type: object}
            strength_normalisation: {description: "see predictive.strength_normalisation.", type: boolean}
            switch_width_nm: {type: number, exclusiveMinimum: 0}
            floor_smoothing: {type: number, exclusiveMinimum: 0}
            degree: {type: integer, minimum: 1}
            time_weight_check_factor: {type: number, minimum: 0}
            submaximal: {description: "Overrides of predictive.submaximal.", type: object}
            max_effort: {description: "Overrides of predictive.max_effort.", type: object}
        default:
          thesis: {}
          credible:
            description: "release free in 40–80° ahead of TDC without braking, mean-speed cost; grip force, friction and moment bounds; joint speeds within ωmax; strength normalised"
            strength_normalisation: true
            limits:
              tangential_force_min_n: 0.0
              tangential_force_from_fraction: 0.1
              grip_force_n: 500.0
              grip_friction_coefficient: 1.0
              grip_moment_nm: 10.0
              joint_speed_within_wmax: true
            max_effort:
              release_window_deg: [40.0, 80.0]
              effort_cost: time_per_arc
      formulation_scenarios:
        description: >-
          Scenarios that run under each formulation family other than thesis (thesis runs every scenario):
          family → scenario names (names of removed scenarios are ignored). Default: the maximum-effort
          seat set under credible.
        type: object
        additionalProperties: {type: array, items: {type: string}}
        default:
          credible: [neutral, y-5, y-10, x+10, x-10]
      diagnosis:
        description: >-
          Diagnosis of the thesis formulation's push end (issue 12 item 1; handrim.predictive.diagnosis):
          the scenario is solved under thesis, the constraints active in its last share of the push are
          listed with their multipliers, and it is re-solved (refined, verified) with each constraint
          relaxed in turn; written to results/{subject}/predictive/{scenario}/diagnosis.json and drawn on a
          page of that scenario's report.
        type: object
        default: {}
        additionalProperties: false
        properties:
          enabled: {description: "Run the diagnosis.", type: boolean, default: true}
          scenario: {description: "The (max_effort) scenario diagnosed.", type: string, default: neutral}
          last_fraction:
            description: "Share of the push (at its end) whose active constraints are listed."
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.1
          release_window_deg:
            description: >-
              The 'arc end' relaxation: release free between these contact angles (deg ahead of top dead
              centre) with the time-per-arc cost (a free release under a plain time cost would take the
              earliest release).
            type: array
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: [40.0, 80.0]
          activation_factor:
            description: "The 'torque bounds' relaxation: every activation-torque bound times this factor."
            type: number
            exclusiveMinimum: 1
            default: 2.0
          torque_rate_factor:
            description: "The 'torque-rate bounds' relaxation: every torque-rate bound times this factor."
            type: number
            exclusiveMinimum: 1
            default: 10.0
          joint_speed_deg_s:
            description: "The 'speed bounds' relaxation: the joint-speed bound (deg/s) raised to this."
            type: number
            exclusiveMinimum: 0
            default: 1.0e+5
      seat_table_scenarios:
        description: Scenarios (max_effort) that form the seat table (Table 5.2 analogue), in order; names of removed scenarios are ignored.
        type: array
        items: {type: string}
        default: []
      reference_push:
        description: >-
          Path of the reference push table (planar angles, torques, hand forces; columns in
          handrim.predictive.inputs), with {results} and {subject} placeholders. It gives the subject's
          grip and push-start posture (unless session.yaml has push_start_posture_deg), the start, end and
          duration of A and B, B's initial wheel speed and the RMSDs; empty = none (then session.yaml must
          give the posture and the config the numbers).
        type: string
        default: "{results}/{subject}/invdyn/push_2d.csv"
  trends:
    description: >-
      Seat-trend experiments (issue 12; docs/method.md §8.8, handrim.predictive.trends): the maximum-effort
      seats solved, refined and verified under formulation variants, to show which modelling choice, if
      any, reverses each of the thesis's seat trends (Brown 2018 Table 5.2, §5.3). Writes
      results/{subject}/predictive/seat_trends.csv, seat_trends_summary.csv and seat_trends.pdf.
    type: object
    default: {}
    additionalProperties: false
    properties:
      enabled: {description: "Run the experiments (45 maximum-effort solves with the default variants).", type: boolean, default: true}
      seats:
        description: Seat scenarios (keys of predictive.scenarios, max_effort) solved under every variant.
        type: array
        items: {type: string}
        default: [neutral, y-5, y-10, x+10, x-10]
      variants:
        description: >-
          Variant name → {label, description, formulation, overrides}. overrides holds predictive
          formulation keys merged onto the predictive section as a formulation family's overrides are
          (shared keys such as strength_normalisation, objective, bounds; the max_effort or submaximal
          block; scenario = onto every seat scenario's own entry); formulation names a formulation family
          (predictive.formulations) to resolve the seats under, thesis = today's formulation. Fixed
          modelling alternatives, never values tuned to the thesis's numbers.
        type: object
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            label: {description: "Label in tables and figures.", type: string}
            enabled: {description: "Run this variant (false = kept for an explicit run, e.g. --config).", type: boolean, default: true}
            description: {description: "What the variant changes and why (its source).", type: string}
            formulation: {description: "Formulation family the seats are resolved under.", type: string, default: thesis}
            overrides: {description: "Predictive formulation keys overridden.", type: object, default: {}}
        default:
          baseline:
            label: thesis formulation
            description: The maximum-effort formulation as configured (the predictive stage's seat set).
          torso_0deg:
            label: torso 0° (5° more upright)
            description: >-
              The push starts with the torso vertical instead of the thesis's 5° (§5.3: "upright at 5°" to
              avoid leverage from the backrest): is the trend an effect of where the torso starts?
            overrides: {max_effort: {torso_start_deg: 0.0}}
            enabled: false  # measured: > 1 h for five seats on 2 shared cores; Y −5 hit the iteration limit, Y −10 locally infeasible
          torso_10deg:
            label: torso 10° (5° more forward)
            description: The push starts with the torso 5° further forward than the thesis's 5°.
            overrides: {max_effort: {torso_start_deg: 10.0}}
          torso_20deg:
            label: torso 20° (15° more forward)
            description: The push starts with the torso 15° further forward (a step further along the torso angle).
            overrides: {max_effort: {torso_start_deg: 20.0}}
          arc_forward:
            label: arc −5°…+75° (shifted 5° forward)
            description: >-
              The same 80° arc, 5° further forward about top dead centre. The thesis took contact and release
              from another athlete and does not list them; a start further behind is out of reach at X +10 cm.
            overrides: {max_effort: {contact_start_deg: -5.0, contact_end_deg: 75.0}}
          arc_release_60:
            label: arc −10°…+60° (release 10° earlier)
            description: A 70° arc ending 60° ahead of top dead centre instead of 70°.
            overrides: {max_effort: {contact_end_deg: 60.0}}
          no_shoulder_displacement:
            label: no shoulder-displacement constraint
            description: Without the thesis's q_s(t_f) − q_s(0) ≥ 25° (§5.3).
            overrides: {max_effort: {shoulder_displacement_min_deg: null}}
          no_final_torso_speed:
            label: no final torso-speed bound
            description: Without the thesis's final |torso speed| ≤ 1 rad/s (§5.3).
            overrides: {max_effort: {final_torso_speed_max_rad_s: null}}
          strength_normalised:
            label: strength normalised
            description: >-
              Each torque generator's isometric strength at its optimal angle equals the measured isometric
              maximum (predictive.strength_normalisation), instead of that maximum × a(0) × τA(θopt).
            overrides: {strength_normalisation: true}
      resources:
        description: Cluster resources of one variant's job (five seat solves).
        type: object
        default: {}
        additionalProperties: false
        properties:
          mem_mb: {description: "Memory per variant job (MB).", type: integer, minimum: 100, default: 1500}
          runtime_min: {description: "Runtime limit of one variant job (minutes).", type: integer, minimum: 1, default: 60}
  sweep:
    description: >-
      Stage `sweep` — seat-position map (docs/method.md §9): a grid of seat (hip) offsets solved with the
      maximum-effort problem of `base_scenario` as a continuation on one built NLP (the seat offset
      is an NLP parameter), one Snakemake job per grid row (fixed x, walking y), a gathered
      grid.csv, a sensitivity check of the recommendation and sweep.pdf (see handrim.sweep).
    type: object
    default: {}
    additionalProperties: false
    properties:
      enabled:
        description: Build the sweep with `rule all` (false = only when its outputs are asked for).
        type: boolean
        default: true
      base_scenario:
        description: >-
          A max_effort scenario of predictive.scenarios: its formulation is the sweep's, it is solved
          cold with mesh refinement at its own seat, and its final mesh is the mesh of every grid point.
        type: string
        default: neutral
      formulations:
        description: >-
          Formulation families (predictive.formulations) the workflow sweeps: thesis writes
          results/{subject}/sweep/, every other family results/{subject}/sweep/{family}/. The thesis
          sweep's summary.json carries every family's recommendation and whether they agree.
        type: array
        items: {type: string}
        default: [thesis, credible]
      formulation:
        description: >-
          The family of one sweep's solves (set per job by the workflow for each of `formulations`;
          `handrim sweep --formulation` by hand).
        type: string
        default: thesis
      x_cm:
        description: Seat offsets along x (forward), cm — start, stop (inclusive) and step; one row job per value.
        type: object
        default: {}
        additionalProperties: false
        properties:
          start: {description: "First offset (cm).", type: number, default: -10}
          stop: {description: "Last offset (cm, included when on the step).", type: number, default: 10}
          step: {description: "Spacing (cm).", type: number, exclusiveMinimum: 0, default: 2}
      y_cm:
        description: Seat offsets along y (up), cm — start, stop (inclusive) and step; each row job walks these.
        type: object
        default: {}
        additionalProperties: false
        properties:
          start: {description: "First offset (cm).", type: number, default: -10}
          stop: {description: "Last offset (cm, included when on the step).", type: number, default: 10}
          step: {description: "Spacing (cm).", type: number, exclusiveMinimum: 0, default: 2}
      solver:
        description: >-
          IPOPT overrides for every solve of the sweep except the base solve (applied on top of
          predictive.solver, whose jit setting the sweep therefore shares). Keys as in predictive.solver;
          why these values: docs/method.md §8.2.1.
        type: object
        default:
          mu_strategy: monotone
          warm_mu_strategy: adaptive
          warm_mu_init: 1.0e-3
          warm_bound_push: 1.0e-3
          barrier_tol_factor: 100
          warm_ipopt: {mumps_pivot_order: 6, mumps_scaling: 0, mumps_permuting_scaling: 0, mehrotra_algorithm: "yes"}
          refine_ipopt: {mehrotra_algorithm: "no", mu_strategy: monotone}
        additionalProperties: true
      warm_max_iter:
        description: >-
          IPOPT iteration limit of the sweep's warm starts, added to the other warm options
          (predictive.solver's warm_ipopt, unless sweep.solver gives its own: sweep.solver replaces
          predictive.solver key by key). Converged warm starts take 13–43 iterations on the
          default grid; a warm start that is not converging is better continued in steps
          (warm_substeps) than run to predictive.solver.max_iter (docs/method.md §9.2).
        type: integer
        minimum: 1
        default: 150
      warm_substeps:
        description: >-
          When a point's warm start does not converge, continue from the same source seat to the point in
          this many equal steps of the seat offset (each warm from the previous) before a cold restart; 1 =
          no such continuation. Measured: docs/method.md §9.2.
        type: integer
        minimum: 1
        default: 2
      cold_restart:
        description: Solve a point cold (initial guess of the predictive stage) when its warm start fails to converge or no solved seat is available to start from.
        type: boolean
        default: true
      cold_max_iter:
        description: IPOPT iteration limit of a cold start (cold restarts and multistarts; warm starts keep predictive.solver.max_iter).
        type: integer
        minimum: 1
        default: 250
      refine_unverified:
        description: >-
          When no start at a point verifies on the sweep mesh, refine the mesh for that point (warm from
          its best converged solution) until it verifies or the predictive mesh budget is spent.
        type: boolean
        default: true
      branch_tolerance:
        description: Relative objective difference above which two verified optima at a seat count as different branches.
        type: number
        exclusiveMinimum: 0
        default: 1.0e-6
      multistart:
        description: >-
          Cold starts at fixed grid points to detect branch switches of the continuation: every point whose
          row and column index distances from the base seat are multiples of `stride` gets `starts` cold
          solves (start 0 = the initial guess of the predictive stage; start k > 0 = that guess built for a
          push time and with constant activation torques drawn with seed `seed + k`; at the base seat,
          solved from guess 0 already, the starts are numbered from 1). The lowest objective among
          verified starts is accepted.
        type: object
        default: {}
        additionalProperties: false
        properties:
          stride: {description: "Grid-index spacing of the multistart points (0 = none).", type: integer, minimum: 0, default: 5}
          starts: {description: "Cold starts per multistart point.", type: integer, minimum: 1, default: 1}
          seed: {description: "Base seed of the perturbed starts.", type: integer, minimum: 0, default: 20180503}
          push_time_spread: {description: "Guessed push time drawn uniformly within ±this fraction of the kinematic guess's.", type: number, minimum: 0, maximum: 0.9, default: 0.3}
          activation_spread: {description: "Constant activation-torque guesses drawn uniformly within ±this fraction of each joint's bounds.", type: number, minimum: 0, maximum: 1, default: 0.5}
      criteria:
        description: >-
          Criteria of the recommendation (grid.csv column → min or max); the best verified seat of each is
          reported. mean_wheel_speed_rad_s (arc / push time) is what both formulation families' costs
          maximise: under thesis (fixed arc) it ranks seats exactly as push time does; under credible
          (free release) push time alone is not comparable across seats.
        type: object
        additionalProperties: {type: string, enum: [min, max]}
        default: {push_time_s: min, peak_shoulder_torque_nm: min, peak_abs_elbow_torque_nm: min, fef_impulse: max, mean_wheel_speed_rad_s: max}
      sensitivity:
        description: >-
          Re-solve the seats recommended for push time and peak shoulder torque, and their neighbours,
          with torque-generator parameters at ±1 standard error (params.json), warm from the grid's solutions.
        type: object
        default: {}
        additionalProperties: false
        properties:
          enabled: {description: "Run the sensitivity re-solves.", type: boolean, default: true}
          criteria:
            description: Criteria (keys of `criteria`) whose best seat is re-solved.
            type: array
            items: {type: string}
            default: [push_time_s, peak_shoulder_torque_nm]
          radius:
            description: Neighbours within this many grid steps (Chebyshev distance) are re-solved too.
            type: integer
            minimum: 0
            default: 1
          variants:
            description: >-
              Parameter sets, each at −1 and +1 standard error of the shoulder and elbow generators: t0 = the
              fitted T0 of all four Yeadon curves; strength = the activation-torque bounds (isometric maxima)
              scaled by the relative standard error of T0; amin = the fitted amin.
            type: array
            items: {type: string, enum: [t0, strength, amin]}
            default: [t0, strength]
      resources:
        description: Cluster resources of the solve rules (Snakemake resources mem_mb and runtime in minutes).
        type: object
        default: {}
        additionalProperties: false
        properties:
          mem_mb: {description: "Memory per solve job (MB).", type: integer, minimum: 100, default: 1500}
          base_runtime_min: {description: "Runtime limit of the base job (base solve + the y0 line).", type: integer, minimum: 1, default: 20}
          row_runtime_min: {description: "Runtime limit of one row job.", type: integer, minimum: 1, default: 20}
          sensitivity_runtime_min: {description: "Runtime limit of the sensitivity job.", type: integer, minimum: 1, default: 30}
required: [subjects]
