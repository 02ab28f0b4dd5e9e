# JSON Schema (draft 2020-12) of the exomuscle configuration, enforced at start-up by exomuscle.config.validate.
# One block per top-level section, in pipeline order; later stages append their own section at the end
# (muscles, doe, ocp, rsm, ga, exo) and shared shapes go under $defs. Every object is closed
# (additionalProperties: false) so a misspelt key is an error, not a silently ignored setting. Every property
# has a description (one sentence, with its unit) and, where the default study has one, a default.
$schema: https://json-schema.org/draft/2020-12/schema
title: exomuscle configuration
description: One study of the upper-limb musculoskeletal pipeline, from recordings to the report.
type: object
additionalProperties: false

properties:

  # --- study identity and data location -----------------------------------------------------------------
  study:
    description: Name of the study, used as the folder name under results/ so studies never overwrite each other.
    type: string
    pattern: ^[A-Za-z0-9_-]+$
    default: synthetic
  data_root:
    description: Folder of the shared data (real recordings, Holzbaur reference models), relative to the working directory; the real-data study reads its recordings there, and the muscle reference is regenerated in OpenSim when the models are there (otherwise the committed curves are used).
    type: string
    minLength: 1
    default: ../shared

  # --- subject -------------------------------------------------------------------------------------------
  subject:
    description: The simulated subject of the synthetic study (the real-data study lists its subjects in recordings.files.subjects).
    type: object
    additionalProperties: false
    default: {}
    properties:
      id:
        description: Subject identifier, used in result file names.
        type: string
        pattern: ^[A-Za-z0-9_-]+$
        default: s01
      sex:
        description: Sex of the subject, which selects the anthropometric table for segment masses and inertias.
        type: string
        enum: [male, female]
        default: male
      age_y:
        description: Age of the subject in years.
        type: number
        minimum: 0
        maximum: 120
        default: 25
      mass_kg:
        description: Body mass of the subject in kilograms.
        type: number
        minimum: 20
        maximum: 250
        default: 90.0
      height_m:
        description: Standing height of the subject in metres.
        type: number
        minimum: 1.0
        maximum: 2.5
        default: 1.93

  # --- tasks ---------------------------------------------------------------------------------------------
  tasks:
    description: "Tasks of the study, each once: efe (elbow flexion-extension), es (eat with a spoon), zc (zip your coat), ar (arm frontal reach)."
    type: array
    minItems: 1
    uniqueItems: true
    items:
      $ref: "#/$defs/task"
    default: [efe, es, zc, ar]

  # --- recordings ----------------------------------------------------------------------------------------
  recordings:
    description: Where the marker recordings come from, generated (synthetic) or read from files (real data).
    type: object
    additionalProperties: false
    default: {}
    properties:
      source:
        description: "Origin of the recordings: synthetic (generated from the subject, runs offline) or files (real recordings under data_root)."
        type: string
        enum: [synthetic, files]
        default: synthetic
      lab_up_axis:
        description: Laboratory axis that points up (against gravity) in the marker coordinates.
        type: string
        enum: [x, y, z]
        default: z
      synthetic:
        description: Settings of the synthetic recordings (read only when source is synthetic).
        type: object
        additionalProperties: false
        default: {}
        properties:
          seed:
            description: Seed of the random generator, so the same config gives the same recordings.
            type: integer
            minimum: 0
            default: 2026
          rate_hz:
            description: Sampling rate of the generated marker trajectories in hertz.
            type: number
            minimum: 10
            maximum: 1000
            default: 100.0
          markerset:
            $ref: "#/$defs/markerset"
            description: "Marker set placed on the model: the stem of a committed resources/markersets/<stem>.yaml, or a marker-set file of your own named by a path ending in .yaml or .yml (relative to data_root, or absolute)."
            default: study_29
          noise_mm:
            description: RMS of the 3-D measurement noise vector added to every marker and frame, in millimetres.
            type: number
            minimum: 0
            maximum: 10
            default: 1.0
          landmark_error_mm:
            description: 3-D RMS palpation error of the anatomical landmarks in millimetres, invisible to calibration.
            type: number
            minimum: 0
            maximum: 20
            default: 1.0
          placement_error_mm:
            description: 3-D RMS placement error of the technical (skin) markers in millimetres, which calibration recovers.
            type: number
            minimum: 0
            maximum: 30
            default: 5.0
          soft_tissue_artefact_mm:
            description: Amplitude of the soft-tissue artefact (skin sliding over bone with the joint angles) in millimetres.
            type: number
            minimum: 0
            maximum: 30
            default: 0.0
          thorax_sway_deg:
            description: Amplitude of the thorax sway in the laboratory in degrees.
            type: number
            minimum: 0
            maximum: 20
            default: 2.0
      files:
        description: The real-data study, its subjects and one recording per task (required when source is files).
        type: object
        additionalProperties: false
        required: [subjects, tasks]
        properties:
          subjects:
            description: Recorded subjects, by subject identifier (letters, digits, _ and -).
            type: object
            minProperties: 1
            propertyNames:
              pattern: ^[A-Za-z0-9_-]+$
            additionalProperties:
              $ref: "#/$defs/recorded_subject"
              description: One recorded subject, its anthropometry and calibration trials.
          tasks:
            description: The recording used for each study task, by task identifier (efe, es, zc, ar).
            type: object
            minProperties: 1
            additionalProperties: false
            properties:
              efe:
                $ref: "#/$defs/task_recording"
                description: Recording of the elbow flexion-extension task.
              es:
                $ref: "#/$defs/task_recording"
                description: Recording of the eat-with-a-spoon task.
              zc:
                $ref: "#/$defs/task_recording"
                description: Recording of the zip-your-coat task.
              ar:
                $ref: "#/$defs/task_recording"
                description: Recording of the arm frontal reach task.
    # The real-data study cannot run without its file list.
    if:
      properties:
        source:
          description: The real-data study.
          const: files
      required: [source]
    then:
      required: [files]

  # --- kinematics ----------------------------------------------------------------------------------------
  kinematics:
    description: Kinematic identification, from markers to joint angles (calibration, inverse kinematics, filtering).
    type: object
    additionalProperties: false
    default: {}
    properties:
      calibration:
        description: How the subject's model is fitted to the static and functional trials.
        type: object
        additionalProperties: false
        default: {}
        properties:
          scaling:
            description: "Segment scaling: static (fitted to the static trial's landmarks) or height (proportional to the subject's height)."
            type: string
            enum: [static, height]
            default: static
          glenohumeral_centre:
            description: "Glenohumeral joint centre: score (functional SCoRE fit of the functional trial) or model (the scaled model's centre)."
            type: string
            enum: [score, model]
            default: score
          elbow_axis:
            description: "Elbow flexion axis: sara (functional SARA fit of the functional trial) or model (the scaled model's axis)."
            type: string
            enum: [sara, model]
            default: model
          relocate_markers:
            description: Whether the technical markers are moved to where the static trial sees them on the model (true or false).
            type: boolean
            default: true
      ik:
        description: Inverse kinematics, a weighted least-squares fit of the model's markers to the recorded ones at every frame.
        type: object
        additionalProperties: false
        default: {}
        properties:
          max_gap_frames:
            description: Longest run of missing frames of one marker that is filled by interpolation, in frames (longer gaps stay missing).
            type: integer
            minimum: 0
            maximum: 100
            default: 10
          max_iterations:
            description: Maximum number of solver iterations per frame (dimensionless count).
            type: integer
            minimum: 1
            maximum: 10000
            default: 100
          tolerance:
            description: Convergence tolerance of the per-frame least-squares solver (relative, dimensionless).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e-3
            default: 1.0e-10
          marker_weights:
            description: Weights of named markers in the fit (dimensionless, relative), replacing the marker set's weights for those markers.
            type: object
            default: {}
            additionalProperties:
              description: Relative weight of this marker (0 ignores it).
              type: number
              minimum: 0
      filter:
        description: Zero-lag low-pass Butterworth filter of the identified joint angles before differentiation.
        type: object
        additionalProperties: false
        default: {}
        properties:
          cutoff_hz:
            description: Cut-off frequency of the low-pass filter in hertz (must be below half the sampling rate).
            type: number
            minimum: 0.1
            maximum: 50
            default: 6.0
          order:
            description: Order of the Butterworth design, applied forward then backward so the effective order is twice this (dimensionless).
            type: integer
            minimum: 1
            maximum: 8
            default: 4

  # --- dynamics ------------------------------------------------------------------------------------------
  dynamics:
    description: Inverse dynamics, from joint angles to joint torques.
    type: object
    additionalProperties: false
    default: {}
    properties:
      gravity_m_s2:
        description: Magnitude of gravitational acceleration in metres per second squared, pointing down the laboratory's up axis.
        type: number
        minimum: 0
        maximum: 20
        default: 9.81

  # --- muscles -------------------------------------------------------------------------------------------
  muscles:
    description: The seven elbow muscles (Table 3.1, Appendix C) and their validation against the Holzbaur model.
    type: object
    additionalProperties: false
    default: {}
    properties:
      variant:
        description: Path variant the later stages use - printed (Appendix C as printed), corrected (misprints fixed, BRA's conditional points switched smoothly) or wrapped (corrected plus the elbow cylinder for TRI and BRA).
        type: string
        enum: [printed, corrected, wrapped]
        default: corrected
      conditional_switch_deg:
        description: Width in degrees of the logistic blend that switches a conditional via point on or off (smaller is closer to the reference's step, larger is smoother for the solver).
        type: number
        exclusiveMinimum: 0
        maximum: 20
        default: 2.0
      validation:
        description: The length and moment-arm sweep compared with the reference curves (the study's Figures 3.5-3.6, Tables 3.2-3.3).
        type: object
        additionalProperties: false
        default: {}
        properties:
          variants:
            description: Path variants to validate, each reported against every reference model.
            type: array
            items: {type: string, enum: [printed, corrected, wrapped]}
            minItems: 1
            uniqueItems: true
            default: [printed, corrected, wrapped]
          elbow_range_deg:
            description: First and last elbow flexion angle of the sweep in degrees (0 = full extension); the reference covers 0 to 130.
            type: array
            items: {type: number, minimum: 0, maximum: 130}
            minItems: 2
            maxItems: 2
            default: [0, 130]
          step_deg:
            description: Step of the sweep in degrees; must divide the range into whole steps on the reference's 1-degree grid.
            type: number
            minimum: 1
            maximum: 10
            default: 1.0

  # --- ocp -----------------------------------------------------------------------------------------------
  ocp:
    description: The optimal control problem of muscle-force quantification (Eq. 4.1-4.9), solved per design point.
    type: object
    additionalProperties: false
    default: {}
    properties:
      n_intervals:
        description: Number of collocation intervals over the trial.
        type: integer
        minimum: 2
        maximum: 400
        default: 50
      degree:
        description: Degree of the Radau collocation polynomials (collocation points per interval).
        type: integer
        minimum: 1
        maximum: 9
        default: 3
      controls:
        description: Where the controls (Q_H and F_M) are discretised - collocation (a value at every collocation point, the default) or interval (constant over each interval, the study's choice; its muscle forces need several times more intervals to stop changing, see benchmarks/ocp_levers.py).
        type: string
        enum: [collocation, interval]
        default: collocation
      force_rate_weight:
        description: Weight p_dF of the force-rate term p_dF * sum_k sum_i ((F_i,k+1 - F_i,k)/F_max,i)^2 / (t_k+1 - t_k) over neighbouring control samples (about the integral of (dF/dt / F_max)^2, in 1/s), added to the objective of the arm-and-muscles model to remove the forces' chattering between collocation points; 0 leaves it out. Not a design weight - this is its value at the study's muscle weight of the cost (Table 4.13), and a solve at other weights uses force_rate_weight * p_Mu / that p_Mu, so the term keeps its share of the muscle term. The default 1e-3 takes every active muscle's roughness below 0.2 on every task and cost of both studies at the study's weights, for at most +1.5 % on their objective (benchmarks/force_smoothing.py; config/README.md).
        type: number
        minimum: 0
        maximum: 1.0
        default: 1.0e-3
      force_rate_order:
        description: "The differences the force-rate term takes (exomuscle.ocp.parts.RateTerm): 1, the first differences (about the integral of the force's rate squared); 2, the second differences of neighbouring control samples in the same units, which remove the forces' alternation between collocation points as strongly and hold back a fast but smooth change far less."
        type: integer
        enum: [1, 2]
        default: 2
      initial_forces:
        description: "The forces' initial guess (exomuscle.ocp.study_models.INITIAL_FORCES): floor, every muscle at 1 % of F_max and the generalised forces carrying inverse dynamics; elbow_sharing, the elbow's inverse-dynamics torque shared among the muscles of its sign as Crowninshield's optimum on the elbow alone would (F proportional to d PCSA^2), the generalised forces carrying the rest. A guess changes IPOPT's path, so the iterations and, for Wen's non-convex cost, the local minimum (benchmarks/ocp_speed.py --initial-forces)."
        type: string
        enum: [floor, elbow_sharing]
        default: floor
      points_per_job:
        description: Design points one Snakemake job solves with one NLP build (1 for the widest fan-out on a cluster, more to amortise the build on one machine).
        type: integer
        minimum: 1
        maximum: 1000
        default: 4
      beta_elbow:
        description: Factor beta on the squared elbow-flexion torque when muscles are present (Eq. 4.5), so that the muscles rather than the joint produce it.
        type: number
        minimum: 1
        maximum: 1.0e+9
        default: 1000.0
      generalised_forces:
        description: What each coordinate's generalised force Q_H stands for and its price in the torque term Q = integral of sum (Q_H/tau_opt)^2 (exomuscle/ocp/pricing.py). With muscles, a coordinate they actuate has a reserve (kept weak, so the muscles carry the joint), any other a residual (standing in for the muscles the model leaves out); without muscles every Q_H is a residual. tau_opt is in N m against 1 N m, so the study's weights keep their meaning.
        type: object
        additionalProperties: false
        default: {}
        properties:
          pricing:
            description: study (Eq. 4.5 - beta_elbow on the squared elbow torque when muscles act, 1 elsewhere, i.e. tau_opt = 1/sqrt(beta_elbow) N m on the elbow and 1 N m on every other coordinate) or optimal_force (the optimal torque of each role, optimal_force_nm, and of the coordinates named in coordinates).
            type: string
            enum: [study, optimal_force]
            default: study
          reserves:
            description: The coordinates whose Q_H is a reserve when muscles act (each must be crossed by a muscle of the model); every other coordinate's is a residual.
            type: array
            items: {type: string}
            default: [elbow_flexion]
          optimal_force_nm:
            description: The optimal torque tau_opt (N m) of a reserve and of a residual, with pricing optimal_force.
            type: object
            additionalProperties: false
            default: {}
            properties:
              reserve: {description: tau_opt of a reserve (N m)., type: number, exclusiveMinimum: 0, default: 0.01}
              residual: {description: tau_opt of a residual (N m)., type: number, exclusiveMinimum: 0, default: 1.0}
          coordinates:
            description: tau_opt (N m) of named coordinates, over their role's (pricing optimal_force only).
            type: object
            additionalProperties: {description: tau_opt of the named coordinate (N m)., type: number, exclusiveMinimum: 0}
            default: {}
      wen:
        description: Wen cost (Eq. 4.9) settings.
        type: object
        additionalProperties: false
        default: {}
        properties:
          epsilon:
            description: Smoothing of the cube root, s*(s^2+epsilon^2)^(-1/3), in the units of the sum of cubes ((N/m^2)^3); the real cube root has infinite slope at 0. The default (1e2 N/m^2)^3 smooths only where the net muscle stress is below 0.01 N/cm^2 (benchmarks/wen_smoothing.py - smaller is no slower, larger changes the forces).
            type: number
            exclusiveMinimum: 0
            default: 1.0e+6
          torque:
            description: Elbow torque in the co-contraction factor x_s = 6.67 Q_E + 7.57 - inverse_dynamics (the identified net torque, a fixed input) or control (the residual torque Q_H of the problem).
            type: string
            enum: [inverse_dynamics, control]
            default: inverse_dynamics
          hessian:
            description: IPOPT's Newton model of the Wen term - convex (its second derivatives made positive semi-definite, the gradient and hence the optimum exact; 70 iterations, 2.8 s at the study's weights) or exact (284 iterations, 22 s, a higher local minimum; benchmarks/ocp_levers.py --sections wen).
            type: string
            enum: [convex, exact]
            default: convex
      bounds:
        description: Box bounds of the problem beyond the joint limits and 0 <= F_M <= F_max.
        type: object
        additionalProperties: false
        default: {}
        properties:
          velocity_rad_s:
            description: Bound on every joint velocity in radians per second.
            type: number
            exclusiveMinimum: 0
            default: 20.0
          torque_nm:
            description: Bound on every joint torque Q_H in newton metres.
            type: number
            exclusiveMinimum: 0
            default: 500.0
      ipopt:
        description: IPOPT options for every solve (the print level stays 0, MUMPS single-threaded).
        type: object
        additionalProperties: false
        default: {}
        properties:
          tol:
            description: IPOPT's convergence tolerance (scaled NLP error).
            type: number
            exclusiveMinimum: 0
            maximum: 1.0e-2
            default: 1.0e-6
          max_iter:
            description: Iteration limit; a solve stopped by it is kept and flagged success false.
            type: integer
            minimum: 1
            maximum: 100000
            default: 3000
          mumps_scaling:
            description: MUMPS scaling strategy (IPOPT option; 0 = none, 77 = automatic).
            type: integer
            default: 0
          mumps_pivot_order:
            description: MUMPS pivot ordering (IPOPT option; 0 = AMD, 7 = automatic).
            type: integer
            default: 0
      study_weights:
        description: The study's optimal weights (Table 4.13), solved first for the task named here with each model and cost.
        type: object
        additionalProperties: false
        default: {}
        properties:
          task:
            description: Task of the first solves (the study calibrates on E.FE).
            $ref: "#/$defs/task"
            default: efe
          aom:
            description: Weights of the arm-only model.
            default: {p_T: 6.3e+3, p_Q: 1.6e-5, p_Mu: 0.0}
            type: object
            additionalProperties: false
            required: [p_T, p_Q, p_Mu]
            properties:
              p_T: {description: Weight of the squared tracking error of q (Eq. 4.4)., type: number, minimum: 0}
              p_Q: {description: Weight of the squared joint torques (Eq. 4.5)., type: number, minimum: 0}
              p_Mu: {description: Weight of the muscle cost (Eq. 4.6); 0 for the arm-only model., type: number, minimum: 0}
          amm-cr:
            description: Weights of the arm-and-muscles model with the Crowninshield cost.
            default: {p_T: 7.3e+3, p_Q: 1.5e-5, p_Mu: 8.9e-9}
            type: object
            additionalProperties: false
            required: [p_T, p_Q, p_Mu]
            properties:
              p_T: {description: Weight of the squared tracking error of q (Eq. 4.4)., type: number, minimum: 0}
              p_Q: {description: Weight of the squared joint torques (Eq. 4.5)., type: number, minimum: 0}
              p_Mu: {description: Weight of the muscle cost (Eq. 4.6); 0 for the arm-only model., type: number, minimum: 0}
          amm-fo:
            description: Weights of the arm-and-muscles model with the Forster cost.
            default: {p_T: 7.8e+3, p_Q: 4.1e-5, p_Mu: 8.0e-4}
            type: object
            additionalProperties: false
            required: [p_T, p_Q, p_Mu]
            properties:
              p_T: {description: Weight of the squared tracking error of q (Eq. 4.4)., type: number, minimum: 0}
              p_Q: {description: Weight of the squared joint torques (Eq. 4.5)., type: number, minimum: 0}
              p_Mu: {description: Weight of the muscle cost (Eq. 4.6); 0 for the arm-only model., type: number, minimum: 0}
          amm-wen:
            description: Weights of the arm-and-muscles model with the Wen cost.
            default: {p_T: 6.8e+3, p_Q: 3.4e-5, p_Mu: 9.9e-9}
            type: object
            additionalProperties: false
            required: [p_T, p_Q, p_Mu]
            properties:
              p_T: {description: Weight of the squared tracking error of q (Eq. 4.4)., type: number, minimum: 0}
              p_Q: {description: Weight of the squared joint torques (Eq. 4.5)., type: number, minimum: 0}
              p_Mu: {description: Weight of the muscle cost (Eq. 4.6); 0 for the arm-only model., type: number, minimum: 0}

  # --- rsm -----------------------------------------------------------------------------------------------
  rsm:
    description: Weight calibration by response surface methodology (ch. 4.1.2) - step 1 (p_T, p_Q) with the arm-only model, step 2 (p_T, p_Q, p_Mu) per muscle cost with the arm-and-muscles model.
    type: object
    additionalProperties: false
    default: {}
    properties:
      task:
        description: Task the weights are calibrated on (the study uses E.FE, on which Wen's cost was calibrated).
        $ref: "#/$defs/task"
        default: efe
      parametrisation:
        description: What the response surfaces are functions of, one whole search (both steps) per entry, each under results/rsm/<study>/<parametrisation>/ - weights (the study's - the weights p_T, p_Q, p_Mu coded by `coding`) and ratio (beyond the study - log10 of p_Q/p_T and p_Mu/p_T with p_T fixed, see `ratio`). The first entry's optimum is the calibrated weights (optimal_weights.csv, calibration_vs_thesis.csv); parametrisation_comparison.csv puts every entry's optimum and verification side by side.
        type: array
        items: {type: string, enum: [weights, ratio]}
        uniqueItems: true
        minItems: 1
        default: [weights, ratio]
      n_center:
        description: Centre points of every design (the study - 5). They are identical deterministic solves - solved once, kept as replicates in the tables.
        type: integer
        minimum: 1
        maximum: 20
        default: 5
      coding:
        description: How coded factors map to weights - linear (Eq. 4.10 as the study, the centre of [1e2, 1e4] is 5.05e3) or log10 (Eq. 4.10 on log10 of the weights, the centre is 1e3; beyond the study).
        type: string
        enum: [linear, log10]
        default: linear
      max_iterations:
        description: Design-space iterations of one search before it stops unconverged (recorded as such, the verification still runs at the last optimum).
        type: integer
        minimum: 1
        maximum: 20
        default: 6
      desirability:
        description: Derringer-Suich desirability of the responses (all minimised) and the study's design-space update rule.
        type: object
        additionalProperties: false
        default: {}
        properties:
          threshold:
            description: A factor whose optimum sits at a bound keeps its space when the overall desirability exceeds this everywhere (the study - 0.9).
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.9
          scope:
            description: Where "everywhere" is checked - space (the whole coded box) or profile (the factor's own profile through the optimum).
            type: string
            enum: [space, profile]
            default: space
          responses:
            description: Per response, the desirability's low and high values (null - the observed minimum and maximum of the design), shape exponent and weight in the geometric mean.
            type: object
            additionalProperties: false
            default: {}
            properties:
              rmse_traj_mm:
                description: RMSE of the wrist trajectory (mm).
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0}
              iter:
                description: IPOPT iterations.
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0}
              rrmse_q_pct:
                description: rRMSE of the muscles' elbow torque (%), step 2 only.
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0}
              antagonist_share_pct:
                description: "The antagonists' share of the absolute muscle moment about the elbow (%), step 2 only; target 5 % (config/README.md, plausibility)."
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0, target: 5.0}
              residual_muscle_share_pct:
                description: "The modelled muscles' share of the residual coordinates' torque (%), step 2 only; target 20 %."
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0, target: 20.0}
              peak_activation:
                description: "The largest F/F_max of any muscle, step 2 only; target 0.6."
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0, target: 0.6}
              reserve_peak_share_pct:
                description: "A reserve's peak over its joint's peak torque (%), step 2 only; target 10 % (OpenSim's guideline)."
                $ref: "#/$defs/desirability"
                default: {low: null, high: null, shape: 1.0, weight: 1.0, target: 10.0}
      step1:
        description: Initial design space of step 1 (the study - [1, 1e2] x [1e-6, 1e-4]).
        type: object
        additionalProperties: false
        default: {}
        properties:
          p_T:
            description: Bounds of p_T.
            $ref: "#/$defs/weight_range"
            default: [1.0, 1.0e+2]
          p_Q:
            description: Bounds of p_Q.
            $ref: "#/$defs/weight_range"
            default: [1.0e-6, 1.0e-4]
      step2:
        description: Step 2, per muscle cost. Editing it reruns nothing of step 1.
        type: object
        additionalProperties: false
        default: {}
        properties:
          costs:
            description: Muscle costs to calibrate.
            type: array
            items: {type: string, enum: [cr, fo, wen]}
            uniqueItems: true
            minItems: 1
            default: [cr, fo, wen]
          design:
            description: Design of the search - fcd (face-centred central composite, the study) or bbd (Box-Behnken, 13 solves instead of 15).
            type: string
            enum: [fcd, bbd]
            default: fcd
          compare_box_behnken:
            description: Also solve a Box-Behnken design on the final space of each cost and put its optimum beside the face-centred design's (the study's future work).
            type: boolean
            default: true
          pmu_search:
            description: Powers of ten tried, in order, for the upper bound of p_Mu's initial space (Table 4.6) - the first 10^e with |p_Mu*Mu| >= the lowest p_Q*Q of step 1's final design (a magnitude - Wen's cost can be negative).
            type: object
            additionalProperties: false
            default: {}
            properties:
              first_exponent: {description: First exponent tried., type: integer, minimum: -30, maximum: 10, default: -12}
              last_exponent: {description: Last exponent tried; no bound by then is an error., type: integer, minimum: -30, maximum: 10, default: 3}
      ratio:
        description: The ratio parametrisation (beyond the study; run when `parametrisation` lists it) - step 1 searches r_Q = log10(p_Q/p_T), step 2 r_Q and r_Mu = log10(p_Mu/p_T) per cost of step2.costs, with p_T fixed; n_center, max_iterations, desirability and step2.pmu_search are shared with the study's parametrisation, the rest of step1 and step2 is not read. Editing it reruns nothing of the study's parametrisation.
        type: object
        additionalProperties: false
        default: {}
        properties:
          p_T:
            description: The fixed p_T (dimensionless weight). The solution depends on the weights' ratios only; p_T's size changes IPOPT's iteration count (the objective is scaled by a fixed factor). 1e3 is the centre on a log scale of the study's final p_T space [1e2, 1e4] (which holds its optimum 6.3e3); measured on the default study, the iterations of Crowninshield's solves at fixed ratios differ by at most 3 between p_T 1e2, 1e3 and 6.3e3, Wen's by up to 40 (config/README.md).
            type: number
            exclusiveMinimum: 0
            default: 1000.0
          r_Q:
            description: Initial space [low, high] of step 1's factor r_Q = log10(p_Q/p_T), in decades (the default spans the ratios of the study's initial space [1, 1e2] x [1e-6, 1e-4]). Step 2 starts on step 1's last r_Q space and r_Mu in [log10(bound/p_T) - 2, log10(bound/p_T)], the bound from the p_Mu bound search. A space whose optimum sits at a bound moves one decade (the study's x10 of a ratio).
            type: array
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: [-8.0, -4.0]
          levels:
            description: Levels of step 1's one-factor design, equally spaced over the coded space (odd, so that the centre is one of them; one centre point solved, n_center kept as replicates). Five leave the quadratic two degrees of freedom for lack of fit, so that its residuals can show a curvature it misses (three would fit any response exactly).
            type: integer
            minimum: 5
            maximum: 21
            default: 5
          scales:
            description: Per response, the scale its quadratic model is fitted on - log10 (Eq. 4.12 on log10 of the response, predictions back on its own scale for the desirability and the RSD), linear (on the response itself) or auto (per iteration, the one Box and Cox's comparison of the residuals prefers). Each fit writes the evidence for every response to fit/scales.csv; config/README.md gives the criterion and the measurements behind the defaults.
            type: object
            additionalProperties: false
            default: {}
            properties:
              rmse_traj_mm: {description: Scale of RMSE_traj's model., $ref: "#/$defs/scale", default: log10}
              iter: {description: Scale of the iterations' model., $ref: "#/$defs/scale", default: auto}
              rrmse_q_pct: {description: Scale of rRMSE_Q's model (step 2)., $ref: "#/$defs/scale", default: log10}
              antagonist_share_pct: {description: Scale of the antagonist share's model (step 2)., $ref: "#/$defs/scale", default: auto}
              residual_muscle_share_pct: {description: Scale of the residual coordinates' muscle share's model (step 2)., $ref: "#/$defs/scale", default: auto}
              peak_activation: {description: Scale of the peak activation's model (step 2)., $ref: "#/$defs/scale", default: auto}
              reserve_peak_share_pct: {description: Scale of the reserve's peak share's model (step 2)., $ref: "#/$defs/scale", default: auto}
          targets:
            description: Per response, a value good enough that anything below it is as good (the desirability's low never falls below it; when every run of a design meets it, the response is fully desirable over the whole space). Without targets, observed ranges make the best run fully desirable however good every run is, and a response that keeps improving as a ratio falls keeps moving the space (config/README.md). null for no target.
            type: object
            additionalProperties: false
            default: {}
            properties:
              rmse_traj_mm: {description: "RMSE_traj (mm) that is tracking enough: 0.1 mm, an order below the study's optimum (0.75 mm) and the markers' accuracy.", type: [number, "null"], exclusiveMinimum: 0, default: 0.1}
              iter: {description: Iterations that are few enough (none by default).,  type: [number, "null"], exclusiveMinimum: 0, default: null}
              rrmse_q_pct: {description: "rRMSE_Q (%) that is close enough to inverse dynamics: 1 %, below the study's 3.5-4.6 % at its optimum.", type: [number, "null"], exclusiveMinimum: 0, default: 1.0}
          pmu_search:
            description: How the p_Mu bound before step 2 is searched (the rule and the exponents of step2.pmu_search are the study's) - `predicted` takes from the first solve's Mu the lowest exponent that can reach the threshold (the optimal Mu cannot rise with its weight), solves the one below it as evidence and goes on upward from there, the same bound in fewer solves (3-4 against 5-12, config/README.md); `exhaustive` tries every exponent from the first, as the study's parametrisation does.
            type: string
            enum: [predicted, exhaustive]
            default: predicted
          indifference_pct:
            description: Per response, how far above the design's best run (in percent of that best value) a run is still as desirable as the best (the desirability's low rises to best x (1 + pct/100), as a target does). IPOPT's iteration count moves by a few iterations between neighbouring weights, differences no quadratic follows; judged on the design's own range, they pulled the optimum from bound to bound and cost the searches several iterations (config/README.md). null for none.
            type: object
            additionalProperties: false
            default: {}
            properties:
              rmse_traj_mm: {description: RMSE_traj's indifference (none by default)., type: [number, "null"], exclusiveMinimum: 0, default: null}
              iter: {description: "The iterations' indifference: 20 %, three or four iterations at the 15-20 the muscle models take.", type: [number, "null"], exclusiveMinimum: 0, default: 20.0}
              rrmse_q_pct: {description: rRMSE_Q's indifference (none by default)., type: [number, "null"], exclusiveMinimum: 0, default: null}
          narrow_to_decades:
            description: Once a search's optimum sits inside its space, one solve there checks its prediction (RSD below 10 % for every response, the verification's criterion); if it misses, each ratio factor wider than this many decades halves around the optimum (never below it) for one more iteration, until every factor is this narrow; null stops at the first space that holds the optimum, without the check. A quadratic over the initial four decades misses the responses between its levels by 10-20 % at the optimum (config/README.md).
            type: [number, "null"]
            exclusiveMinimum: 0
            default: 1.0
          limits:
            description: Per ratio factor, the decades [low, high] its space may never leave; a search whose next space would is stopped, unconverged, with the reason (a guard against a response that improves without end as a ratio falls, e.g. RMSE_traj reaching 6e-5 mm at p_Q/p_T = 1e-12 on the real-data study).
            type: object
            additionalProperties: false
            default: {}
            properties:
              r_Q: {description: Limits of r_Q = log10(p_Q/p_T)., type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-12.0, 2.0]}
              r_Mu: {description: Limits of r_Mu = log10(p_Mu/p_T)., type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-20.0, 2.0]}

  # --- what a physiologist checks before believing a solve's forces -----------------------------------------
  plausibility:
    description: Stated checks every functional-task solve with muscles must pass (exomuscle/muscles/plausibility.py), each an upper limit on one response of its stats.json, optionally for some costs or tasks only; results/tasks/<study>/checks.csv lists every check of every solve, and the reproduction summary names each solve that fails one. An empty mapping checks nothing.
    type: object
    additionalProperties: false
    default: {}
    properties:
      rrmse_q_pct:
        description: rRMSE_Q (%) - the muscles carry the elbow's load (the study's worst is 14.6 %).
        type: object
        additionalProperties: false
        required: [max]
        default: {max: 15.0}
        properties:
          max: {description: The upper limit., type: number}
          costs: {description: The muscle costs the check applies to (every one when absent)., type: array, items: {type: string, enum: [cr, fo, wen]}}
          tasks: {description: The tasks the check applies to (every one when absent)., type: array, items: {type: string, enum: [efe, es, zc, ar]}}
      antagonist_share_pct:
        description: The antagonists' share of the absolute muscle moment about the elbow (%); Crowninshield's cost pays for no opposing force.
        type: object
        additionalProperties: false
        required: [max]
        default: {max: 5.0, costs: [cr]}
        properties:
          max: {description: The upper limit., type: number}
          costs: {description: The muscle costs the check applies to (every one when absent)., type: array, items: {type: string, enum: [cr, fo, wen]}}
          tasks: {description: The tasks the check applies to (every one when absent)., type: array, items: {type: string, enum: [efe, es, zc, ar]}}
      peak_activation:
        description: The largest F/F_max of any muscle at any instant (light daily tasks).
        type: object
        additionalProperties: false
        required: [max]
        default: {max: 0.6, tasks: [es, zc, ar]}
        properties:
          max: {description: The upper limit., type: number}
          costs: {description: The muscle costs the check applies to (every one when absent)., type: array, items: {type: string, enum: [cr, fo, wen]}}
          tasks: {description: The tasks the check applies to (every one when absent)., type: array, items: {type: string, enum: [efe, es, zc, ar]}}
      reserve_peak_share_pct:
        description: A reserve's peak over its joint's peak torque (%; OpenSim's simulation guideline - under 10 %).
        type: object
        additionalProperties: false
        required: [max]
        default: {max: 10.0}
        properties:
          max: {description: The upper limit., type: number}
          costs: {description: The muscle costs the check applies to (every one when absent)., type: array, items: {type: string, enum: [cr, fo, wen]}}
          tasks: {description: The tasks the check applies to (every one when absent)., type: array, items: {type: string, enum: [efe, es, zc, ar]}}
      residual_muscle_share_pct:
        description: The modelled muscles' share of the residual coordinates' torque (RMS over the coordinates they cross and the motion, %).
        type: object
        additionalProperties: false
        required: [max]
        default: {max: 20.0}
        properties:
          max: {description: The upper limit., type: number}
          costs: {description: The muscle costs the check applies to (every one when absent)., type: array, items: {type: string, enum: [cr, fo, wen]}}
          tasks: {description: The tasks the check applies to (every one when absent)., type: array, items: {type: string, enum: [efe, es, zc, ar]}}

  # --- muscle forces during the functional tasks (4.1.3, 4.2.3) ---------------------------------------------
  forces:
    description: The muscle forces of every task of `tasks` with each variant, at the weights `weights` names (the study's Tables 4.14-4.16, Figures 4.10-4.14), one job per (task, variant), under results/tasks/<study>/.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Solve the functional tasks as part of the default target.
        type: boolean
        default: true
      weights:
        description: "Where the weights come from: calibration (the calibration's optimum, results/rsm/<study>/optimal_weights.csv, as the study did), ratio (the optimum of the calibration over weight ratios, rsm.parametrisation must list ratio; the default, the calibration whose optimum verifies), study (the study's Table 4.13, ocp.study_weights). Recorded in every solve's stats.json."
        type: string
        enum: [calibration, ratio, study]
        default: ratio
      variants:
        description: The variants solved per task (the arm-only model is the torque reference; with weights calibration or ratio, each must be calibrated, i.e. aom or a cost of rsm.step2.costs).
        type: array
        items: {type: string, enum: [aom, amm-cr, amm-fo, amm-wen]}
        uniqueItems: true
        minItems: 1
        default: [aom, amm-cr, amm-fo, amm-wen]

  # --- muscle forces against EMG (beyond the study) -------------------------------------------------------
  emg:
    description: "Beyond the study: the muscle forces of a recording with surface EMG (the box lift) solved with each cost at several hand loads and compared with the biceps and triceps envelopes, under results/tasks/<study>/emg/ (comparison.csv, cocontraction.csv, comparison.md) and results/figures/<study>/emg/ (one figure per cost). Needs recordings.source: files and the recording's subject in recordings.files.subjects."
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Run the EMG comparison as part of the default target (`snakemake emg` runs it either way).
        type: boolean
        default: false
      recording:
        description: The recording with markers and EMG (one C3D), and the part of it solved.
        type: object
        additionalProperties: false
        default: {}
        properties:
          subject:
            description: Who performed it, a key of recordings.files.subjects (calibrated by rule calibrate_subject).
            type: string
            pattern: ^[A-Za-z0-9_-]+$
            default: Daphnee
          file:
            description: Path of the C3D (markers and analog channels), relative to data_root.
            type: string
            minLength: 1
            default: motion/pyomeca_box_lift/markers_analogs.c3d
          window_s:
            $ref: "#/$defs/window"
            description: "Part of the recording identified and solved, [t0, t1] in seconds (the box lift's handling, the window of the data authors' own IK: box drawn in, lifted, pushed onto the higher shelf, released)."
            default: [1.56, 4.05]
      channels:
        description: "The EMG channel of each muscle group (its ANALOG label or the name before the '.': Biceps finds Biceps.EMG4); the groups are fixed, biceps = BIClong + BICshort, triceps = TRIlong + TRIlat + TRImed."
        type: object
        additionalProperties: false
        default: {}
        properties:
          biceps: {description: EMG channel of the biceps., type: string, minLength: 1, default: Biceps}
          triceps: {description: EMG channel of the triceps., type: string, minLength: 1, default: Triceps}
      envelope:
        description: The linear envelope (exomuscle.emg.envelope, whose docstring gives the sources of the defaults), computed over the whole recording and sampled at the identified kinematics' times.
        type: object
        additionalProperties: false
        default: {}
        properties:
          band_low_hz: {description: "Band-pass lower edge in Hz (movement artefact below; SENIAM, De Luca 2010).", type: number, exclusiveMinimum: 0, default: 20.0}
          band_high_hz: {description: "Band-pass upper edge in Hz, clipped to nyquist_fraction of the EMG's Nyquist frequency.", type: number, exclusiveMinimum: 0, default: 450.0}
          band_order: {description: Butterworth order of the band-pass (applied forward and backward)., type: integer, minimum: 1, maximum: 8, default: 4}
          lowpass_hz: {description: "Low-pass cut-off of the rectified EMG in Hz (Winter's linear envelope, 3-10 Hz).", type: number, exclusiveMinimum: 0, default: 6.0}
          lowpass_order: {description: Butterworth order of the low-pass (applied forward and backward)., type: integer, minimum: 1, maximum: 8, default: 4}
          nyquist_fraction: {description: The band-pass upper edge may not exceed this fraction of the Nyquist frequency., type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95}
          reference: {description: "Normalise by this value in the channel's units (e.g. an MVC envelope peak in V); null: by the envelope's peak over the recording.", type: [number, "null"], exclusiveMinimum: 0, default: null}
      onoff:
        description: "Bursts for onset and offset times (exomuscle.emg.timing.OnOffSettings): a signal is on above threshold x its range over the window."
        type: object
        additionalProperties: false
        default: {}
        properties:
          threshold: {description: "Fraction of the signal's range above its minimum (0.5: the half-level crossing, unbiased for a zero-lag envelope of a step).", type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.5}
          min_duration_s: {description: Shorter bursts are spikes and are rejected (s)., type: number, minimum: 0, default: 0.05}
          min_gap_s: {description: Shorter dips inside a burst are bridged (s)., type: number, minimum: 0, default: 0.05}
      cocontraction_threshold:
        description: "Co-contraction: both groups above this fraction of their own range at once. Below the onset threshold, where antagonist co-activation sits (at half the range it would be invisible below half the antagonist's peak)."
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.2
      silent_fraction:
        description: "A group whose summed force never exceeds this fraction of its summed peak isometric force is silent: no timing is computed from its solver noise, and the ranking counts it as r = 0."
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.01
      max_lag_s:
        description: "Largest lag (s) searched by the cross-correlation, either way: covers the electromechanical delay (30-100 ms) with margin and stays well below a burst's length (about 0.9 s here), so the search cannot slide onto the other group's burst."
        type: number
        exclusiveMinimum: 0
        default: 0.3
      hand_loads_kg:
        description: "Point masses (kg) held at the grip point, one inverse dynamics and one solve per cost each; 0 is the bare arm. The box's mass is not recorded (config/README.md says why these values)."
        type: array
        items: {type: number, minimum: 0, maximum: 30}
        minItems: 1
        uniqueItems: true
        default: [0.0, 1.5, 3.0, 6.0]
      grip_markers:
        description: Hand markers whose mean is the grip point where the load sits (empty list - the hand's centre of mass); each must be on the hand in the subject's marker set.
        type: array
        items: {type: string, minLength: 1}
        uniqueItems: true
        default: [INDEX, LASTC]
      costs:
        description: The muscle costs solved (the arm-and-muscles model with each).
        type: array
        items: {type: string, enum: [cr, fo, wen]}
        minItems: 1
        uniqueItems: true
        default: [cr, fo, wen]
      weights:
        description: "Where the solves' weights come from: forces (whatever forces.weights says, the default), or calibration, ratio, study as in forces.weights."
        type: string
        enum: [forces, calibration, ratio, study]
        default: forces
      tracking:
        description: "How each hand load's solve prices tracking (exomuscle.emg.tracking): torque_scaled multiplies p_T by the square of the load's torque scale (its inverse dynamics' RMS over the unloaded one's), keeping the calibrated balance between tracking and the torque and muscle terms; calibrated solves every load at the calibrated weights."
        type: string
        enum: [torque_scaled, calibrated]
        default: torque_scaled

  # --- report --------------------------------------------------------------------------------------------
  report:
    description: Figures and the Snakemake report.
    type: object
    additionalProperties: false
    default: {}
    properties:
      dpi:
        description: Resolution of raster figures in dots per inch.
        type: integer
        minimum: 50
        maximum: 600
        default: 120

  # --- NSGA-II weight search (4.1.2.1.2, Table 4.5) ---------------------------------------------------------
  ga:
    description: The study's multi-objective search of the weights with MATLAB's gamultiobj (a controlled elitist NSGA-II), rebuilt on pymoo; every individual is one OCP solve. config/README.md maps each setting to gamultiobj's option.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Run the search as part of the default target (the study's settings take about 10-20 minutes on 2 cores; see benchmarks/ga_search.py).
        type: boolean
        default: true
      task:
        $ref: "#/$defs/task"
        description: The task whose OCP is solved for every individual (the study's E.FE).
        default: efe
      variant:
        description: The OCP whose weights are searched (the study's step 1, the arm-only model).
        type: string
        enum: [aom]
        default: aom
      runner:
        description: Where the solves run.
        type: object
        additionalProperties: false
        default: {}
        properties:
          kind:
            description: "pool: a process pool of the rule's threads on this machine (each worker builds its OCP once); dask: a Dask cluster (see dask)."
            type: string
            enum: [pool, dask]
            default: pool
          threads:
            description: Worker processes of the pool (the rule's threads; Snakemake caps them at --cores); with kind dask, the local cluster's workers when no address or slurm is given.
            type: integer
            minimum: 1
            default: 2
          dask:
            description: The Dask cluster when kind is dask.
            type: object
            additionalProperties: false
            default: {}
            properties:
              address:
                description: A running scheduler's address (tcp://host:8786); null to start a cluster here.
                type: [string, "null"]
                default: null
              slurm:
                description: Keyword arguments of dask_jobqueue.SLURMCluster (install dask-jobqueue), plus jobs, the number of SLURM jobs to scale to; null for none.
                type: [object, "null"]
                default: null
      search:
        description: The search itself (exomuscle.ga.GASettings); the defaults are the study's and, where it kept MATLAB's defaults, gamultiobj's.
        type: object
        additionalProperties: false
        default: {}
        properties:
          bounds:
            description: "Weight -> [low, high], in the weights' own units (the study's: p_T in [1, 1e9], p_Q in [1e-6, 1])."
            type: object
            additionalProperties: {$ref: "#/$defs/weight_range", description: "[low, high] of the weight."}
            propertyNames: {enum: [p_T, p_Q]}
            default: {p_T: [1.0, 1.0e+9], p_Q: [1.0e-6, 1.0]}
          space:
            description: "Space the decision variables live in: log10 of the weights (ours: the bounds span nine and six decades) or linear (what gamultiobj does with these bounds; the study does not say)."
            type: string
            enum: [log10, linear]
            default: log10
          fixed_weights:
            description: Weights passed unchanged to every solve (none for the arm-only model).
            type: object
            additionalProperties: {type: number, minimum: 0, description: The weight's value.}
            default: {}
          pop_size:
            description: Population size (gamultiobj PopulationSize; the study's 20).
            type: integer
            minimum: 2
            default: 20
          max_generations:
            description: Generation limit (MaxGenerations; the study's 200).
            type: integer
            minimum: 1
            default: 200
          stall_generations:
            description: Stall window of the termination (MaxStallGenerations; the study's 50).
            type: integer
            minimum: 1
            default: 50
          function_tolerance:
            description: Stop when the average relative change of the front's spread over the stall window is below this (FunctionTolerance, MATLAB's 1e-4).
            type: number
            minimum: 0
            default: 1.0e-4
          stall_average:
            description: "Average of the spread's changes over the window: geometric (weights halving, as MATLAB documents) or mean."
            type: string
            enum: [geometric, mean]
            default: geometric
          pareto_fraction:
            description: Largest share of the population kept on the best front when other fronts exist (ParetoFraction, MATLAB's 0.35).
            type: number
            minimum: 0
            maximum: 1
            default: 0.35
          crossover:
            description: "intermediate: MATLAB's crossoverintermediate (child = p1 + U[0,1)·ratio·(p2 - p1) per variable, one child per two parents); sbx: pymoo's simulated binary crossover."
            type: string
            enum: [intermediate, sbx]
            default: intermediate
          crossover_ratio:
            description: Ratio of the intermediate crossover (MATLAB's 1.0).
            type: number
            minimum: 0
            default: 1.0
          crossover_fraction:
            description: Share of the next generation made by crossover, the rest by mutation (CrossoverFraction, MATLAB's 0.8).
            type: number
            minimum: 0
            maximum: 1
            default: 0.8
          mutation:
            description: "adaptive_feasible: our implementation of MATLAB's mutationadaptfeasible (random directions kept inside the bounds, the step adapted to the front's progress); pm: pymoo's polynomial mutation."
            type: string
            enum: [adaptive_feasible, pm]
            default: adaptive_feasible
          mating:
            description: "gamultiobj: crossover children and mutation children apart, in CrossoverFraction's shares; pymoo: every child crossed then mutated."
            type: string
            enum: [gamultiobj, pymoo]
            default: gamultiobj
          termination:
            description: "gamultiobj: the generation limit and the stall test of the front's spread; pymoo: pymoo's default multi-objective termination."
            type: string
            enum: [gamultiobj, pymoo]
            default: gamultiobj
          tournament_size:
            description: Players of the tournament selection, on rank then crowding distance in objective space (MATLAB's selectiontournament with 2).
            type: integer
            minimum: 1
            default: 2
          seed:
            description: Seed of the search; the same seed gives the same front, bit for bit.
            type: integer
            minimum: 0
            default: 1
          penalty_fraction:
            description: A solve that does not converge is seen by the selection at its generation's worst converged values plus this fraction of their range (at least penalty_minimum); its real status and responses are kept in evaluations.csv.
            type: number
            minimum: 0
            default: 0.1
          penalty_minimum:
            description: Smallest penalty added to each objective of a failed solve (mm, iterations).
            type: number
            minimum: 0
            default: 1.0
          hv_reference:
            description: "Reference point [rmse_traj_mm, iter] of the hypervolume in convergence.csv (null: from generation 0's worst values plus the penalty)."
            type: [array, "null"]
            items: {type: number}
            minItems: 2
            maxItems: 2
            default: null

  # --- cross-check with OpenSim Moco's MocoInverse (beyond the study) ---------------------------------------
  moco:
    description: "OpenSim Moco's MocoInverse on the exported model with the identified kinematics of `task` prescribed, its muscles made ideal force generators (path actuators, tension = control x F_max, so its effort is the sum of (F/F_max)^2), compared with our solve of `variant` on the same motion in results/tasks/<study>/moco_comparison.csv. Target `snakemake moco`."
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Put the comparison in the default target (rule all), as by default (OpenSim 4.6 with Moco is pinned); a study whose `tasks` lack `task` must turn it off.
        type: boolean
        default: true
      task:
        $ref: "#/$defs/task"
        description: The task whose identified motion both solve (it must be one of `tasks`).
        default: efe
      variant:
        description: Our functional-task solve compared (results/tasks/<study>/<task>/<variant>/, solved at the weights forces.weights names); a muscle variant.
        type: string
        enum: [amm-cr, amm-fo, amm-wen]
        default: amm-cr
      mesh_intervals:
        description: Number of MocoInverse's mesh intervals over the task (its mesh_interval is the task's duration divided by this); Hermite-Simpson, so 2N+1 time points. 50 as our ocp.n_intervals.
        type: integer
        minimum: 2
        maximum: 1000
        default: 50
      convergence_tolerance:
        description: MocoInverse's convergence tolerance (IPOPT tol; Moco's default 1e-3 stops before the forces have converged).
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
        default: 1.0e-6
      constraint_tolerance:
        description: MocoInverse's constraint tolerance (IPOPT constr_viol_tol, in N·m of the dynamics residual).
        type: number
        exclusiveMinimum: 0
        maximum: 1.0
        default: 1.0e-6
      max_iterations:
        description: IPOPT's iteration cap (null for IPOPT's own, 3000).
        type: [integer, "null"]
        minimum: 1
        default: 3000
      min_control:
        description: Lower bound of each muscle's control, a fraction of F_max (0 as our F >= 0; the Millard muscles' own is 0.01).
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
      gravity:
        description: "Gravity of the model Moco solves, in the thorax frame: upright (-y, as rule export_osim writes it) or thorax_mean (the mean over the task of the gravity our solve sees, which turns with the thorax pose; a fixed model cannot follow its sway)."
        type: string
        enum: [upright, thorax_mean]
        default: thorax_mean
      reserves:
        description: A reserve torque actuator (CoordinateActuator) on every coordinate; its control squared enters Moco's effort with weight 1, so a reserve of optimal force R costs as much for a torque R as a muscle at F_max.
        type: object
        additionalProperties: false
        default: {}
        properties:
          pricing:
            description: "ours (the default) prices each reserve as our Crowninshield solve of moco.variant prices its generalised force, from its weights, its optimal torques and its forces (exomuscle.moco.pricing); fixed takes optimal_force_nm and coordinates."
            type: string
            enum: [ours, fixed]
            default: ours
          optimal_force_nm:
            description: With pricing fixed, the optimal force R (N·m per unit control) of the reserves of every coordinate not named in `coordinates`.
            type: number
            exclusiveMinimum: 0
            default: 100.0
          coordinates:
            description: Optimal force (N·m) of the reserve of named coordinates, replacing optimal_force_nm.
            type: object
            default: {elbow_flexion: 1.0}
            additionalProperties:
              description: Optimal force of this coordinate's reserve (N·m per unit control).
              type: number
              exclusiveMinimum: 0
      compare:
        description: Coordinates whose muscle and residual torques the comparison reports (elbow_flexion first).
        type: array
        items: {type: string}
        minItems: 1
        uniqueItems: true
        default: [elbow_flexion, shoulder_flexion, pro_sup]

  exo:
    description: "The exoskeleton of chapter 5.1 (exomuscle.exo): the study's device customised to the subject over the identified kinematics of `tasks` (Eq. 5.1-5.3), checked on every frame, its brace wrenches along each task and a figure of it on the arm, in results/exo/<study>/. Target `snakemake exo`."
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Put the stage in the default target (rule all) when the study has every one of `tasks`.
        type: boolean
        default: true
      tasks:
        description: The tasks whose frames the customisation fits together (the study's ES, ZC and AR); each must be one of the study's `tasks`, all on one subject.
        type: array
        items: {$ref: "#/$defs/task"}
        minItems: 1
        uniqueItems: true
        default: [es, zc, ar]
      flexion_drive:
        description: The shoulder flexion drive, the study's four-bar closed by a ball cut, or a direct drive (a documented option).
        type: string
        enum: [four_bar, direct]
        default: four_bar
      alignment:
        description: "Offsets of the motorised axes from the anatomical ones they assist, per axis (shoulder_abduction, shoulder_flexion, elbow_flexion, pro_sup): {translation_m: [x, y, z] (m), rotation_deg: [rx, ry, rz] (rotation vector, degrees)} in thorax-frame directions; empty: an ideally aligned device."
        type: object
        additionalProperties: false
        default: {}
        properties:
          shoulder_abduction: {$ref: "#/$defs/axis_offset", description: "Offset of the device's shoulder_abduction axis."}
          shoulder_flexion: {$ref: "#/$defs/axis_offset", description: "Offset of the device's shoulder_flexion axis."}
          elbow_flexion: {$ref: "#/$defs/axis_offset", description: "Offset of the device's elbow_flexion axis."}
          pro_sup: {$ref: "#/$defs/axis_offset", description: "Offset of the device's pro_sup axis."}
      initial_dimensions_m:
        description: Initial dimensions set directly (name -> value in m, the angle in rad) instead of their ratio of the subject's measurements (exo.device.dimensions.DIMENSIONS names them); empty uses every ratio.
        type: object
        additionalProperties: {type: number, description: "A dimension's initial value (m, or rad for the angle)."}
        default: {}
      customisation:
        description: The geometric customisation (Eq. 5.1-5.3, exomuscle.exo.customisation).
        type: object
        additionalProperties: false
        default: {}
        properties:
          p_loop:
            description: Weight of the loop-closure term L_c = h'h/2 (h in m and sines of angles), the study's 1e4.
            type: number
            minimum: 0
            default: 10000.0
          p_dist:
            description: Weight of the distance term D = sum alpha_i d_i (m), the study's 1.
            type: number
            minimum: 0
            default: 1.0
          alpha:
            description: The eight distances' coefficients alpha (d1..d8, exo.customisation.proximity), the study's 1 and 5 for the shoulder's d6-d7.
            type: array
            items: {type: number, minimum: 0}
            minItems: 8
            maxItems: 8
            default: [1.0, 1.0, 1.0, 1.0, 1.0, 5.0, 5.0, 1.0]
          regularisation:
            description: "Weight of sum((l - l_ini)/l_ini)^2, which keeps the dimensions the objective hardly sees at their initial values so the optimum is unique (1e-6 let the four-bar's lengths drift a few per cent for a 1e-5 gain in the objective; 1e-3 moves the others by under 0.1 mm)."
            type: number
            minimum: 0
            default: 1.0e-3
          frames_per_task:
            description: Frames of each task in the one NLP (evenly spread, ends included); every frame is checked afterwards.
            type: integer
            minimum: 1
            default: 12
          dimension_bounds:
            description: "[low, high] bounds of every free dimension as ratios of its initial value."
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.5, 2.0]
          fixed:
            description: "Dimensions held at their initial values. The braces' sites by default, as the penalty lets a brace slide to where its closure error weighs least (free, the upper-arm brace ran to its bound, past the elbow)."
            type: array
            items: {type: string}
            uniqueItems: true
            default: [upper_arm_brace_distance, forearm_brace_distance]
          yaw_reach_margin_m:
            description: The yaw links exceed half the rail-to-bearing depth by at least this (m), so they reach the bearing.
            type: number
            minimum: 0
            default: 0.005
          yaw_reach_fraction:
            description: On every frame of the NLP the yaw chain's top-view span P2-P4 stays below this share of its two links' reach, so it never straightens (a singular h_v, where the exact closure is lost) between the frames; without it Newton lost the closure of the customised device at frame 241 of ES.
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.95
          clearance_m:
            description: Every collision gap on the NLP's frames is at least this (m), a margin for the frames between them (every frame is checked in assembly.csv).
            type: number
            minimum: 0
            default: 0.002
          gas_spring_length_m:
            description: "[closed, extended] length of the flexion gas spring (m), kept along every frame; the study gives no model: an assumed 90-160 mm spring."
            type: array
            items: {type: number, minimum: 0}
            minItems: 2
            maxItems: 2
            default: [0.09, 0.16]
          landmarks:
            description: "C7 and the scapula's trigonum spinae (TS) in the distances: each a marker of the subject's model by name, or, for a marker set without it, a point {segment, position} in the segment's unscaled bone frame (m, as the marker sets' priors), scaled with the segment."
            type: object
            additionalProperties: false
            properties:
              c7:
                description: C7 on the thorax, a marker's name or a point.
                oneOf: [{type: string}, {$ref: "#/$defs/segment_point"}]
                default: C7
              ts:
                description: The trigonum spinae on the scapula, a marker's name or a point.
                oneOf: [{type: string}, {$ref: "#/$defs/segment_point"}]
                default: SCAP_TS
            default: {c7: C7, ts: SCAP_TS}
          volumes:
            description: The collision model (exo.customisation.proximity.BodyVolumes); ratios are of the subject's shoulder half-width (torso) and humerus or forearm length.
            type: object
            additionalProperties: false
            default: {}
            properties:
              torso_half_width_ratio: {description: Torso ellipse's lateral half-axis / shoulder half-width (its antero-posterior half-axis is half the incisura-C7 depth)., type: number, exclusiveMinimum: 0, default: 0.80}
              shoulder_radius_ratio: {description: Shoulder sphere's radius (about GH) / humerus length., type: number, exclusiveMinimum: 0, default: 0.17}
              upper_arm_radius_ratio: {description: Upper-arm cylinder's radius / humerus length., type: number, exclusiveMinimum: 0, default: 0.13}
              elbow_radius_ratio: {description: Elbow sphere's radius / forearm length., type: number, exclusiveMinimum: 0, default: 0.15}
              forearm_radius_ratio: {description: Forearm cylinder's radius / forearm length., type: number, exclusiveMinimum: 0, default: 0.14}
              link_radius_m: {description: Radius of the device's link tubes (m)., type: number, minimum: 0, default: 0.012}
              motor_radius_m: {description: Radius of a motor about its point (m; a Dynamixel XH540 is 34 x 58 x 46 mm)., type: number, minimum: 0, default: 0.025}
          smoothing_m:
            description: The epsilon of the distances' smooth norms sqrt(|v|^2 + eps^2) (m), which makes d6-d7 differentiable at zero.
            type: number
            exclusiveMinimum: 0
            default: 1.0e-5
          continuity_joints:
            description: "Device joints whose change between consecutive frames of one task the NLP bounds (the study's continuity constraint; default the redundant yaw chain q2-q4, which could otherwise close a frame on another branch than its neighbours)."
            type: array
            items: {type: string}
            uniqueItems: true
            default: [girdle_yaw_1, girdle_yaw_2, girdle_yaw_3]
          continuity_max_step_rad:
            description: The largest change of each continuity joint between consecutive frames of a task in the NLP (rad).
            type: number
            minimum: 0
            default: 0.5
          brace_error_max_m:
            description: "The largest position error of any brace (m) the penalised closure of Eq. 5.1 may keep on any frame of any task (loop_closure.csv); default the study's worst brace error, 5.70 mm (chapter 5.1). Frames above it between the NLP's frames join the NLP (refinement_rounds)."
            type: number
            exclusiveMinimum: 0
            default: 0.0057
          refinement_rounds:
            description: "How many times the worst frame of each stretch of frames above brace_error_max_m joins the NLP, which is then solved again from its optimum (0: the evenly spread frames only). Frames still above it are logged and flagged in customisation.json (frames_over_cap)."
            type: integer
            minimum: 0
            default: 3
          ipopt:
            description: IPOPT options over the customisation's defaults (tol 1e-8, mumps_scaling 0)
            additionalProperties: true
            type: object
            default: {tol: 1.0e-8, max_iter: 3000}
      figure:
        description: The figure of the device on the arm.
        type: object
        additionalProperties: false
        default: {}
        properties:
          frames_per_task:
            description: Frames drawn per task (evenly spread, ends included).
            type: integer
            minimum: 1
            maximum: 8
            default: 3
      users:
        description: "Subjects of exo.validation.tasks other than the one the device is customised on (exo.tasks'), by their id in recordings.files.subjects: what their refit takes in place of exo.customisation's values."
        type: object
        default: {}
        additionalProperties:
          description: One subject's refit.
          type: object
          additionalProperties: false
          properties:
            landmarks:
              description: C7 and TS for this subject, as exo.customisation.landmarks (both required).
              type: object
              additionalProperties: false
              required: [c7, ts]
              properties:
                c7: {description: C7 on the thorax, a marker's name or a point., oneOf: [{type: string}, {$ref: "#/$defs/segment_point"}]}
                ts: {description: The trigonum spinae on the scapula, a marker's name or a point., oneOf: [{type: string}, {$ref: "#/$defs/segment_point"}]}
      validation:
        description: "The validation of chapter 5.2-5.3 (exomuscle.exo.validation): the arm-and-muscles OCP of each of `tasks` with the customised device attached (its motors playing the torques they were designed to give, or optimised with the muscles: motor_torques), at the functional-task stage's weights (forces.weights), one job per (task, cost) in results/exo/<study>/validation/<task>/<cost>/; Tables 5.2-5.3 in results/exo/<study>/validation.csv and one figure per task (like Figures 5.5-5.7). Target `snakemake exo_validation`."
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled:
            description: Put the validation in the default target (with the exo stage, exo.enabled) when forces.enabled and forces.variants holds amm-<cost> of every one of `costs`. On by default (its solves cost about the arm's with device_kinematics prescribed; benchmarks/exo_validation.py); `snakemake exo_validation` runs it alone.
            type: boolean
            default: true
          tasks:
            description: "The tasks validated ([] - exo.tasks). A task recorded on another subject than exo.tasks' is validated with the device refitted to its subject: the customisation over that subject's tasks of this list, in results/exo/<study>/users/<subject>/ (exo.users gives what differs for it)."
            type: array
            items: {$ref: "#/$defs/task"}
            uniqueItems: true
            default: []
          costs:
            description: The muscle costs solved with the device (the study's Cr, Fo, Wen); each needs amm-<cost> in forces.variants (its no-device reference).
            type: array
            items: {type: string, enum: [cr, fo, wen]}
            minItems: 1
            uniqueItems: true
            default: [cr, fo, wen]
          motors:
            description: "Catalogue model (resources/exo/motors.csv) of each device motor, by motor name (shoulder_abduction, shoulder_flexion_front, shoulder_flexion_rear, elbow_flexion, pro_sup), until the dynamic sizing selects them; the default is the study's final selection (Table 5.1, A7/S1: XH540-W270 at S.AA, two at S.FE and at E.FE, XM430-W350 at F.PS). A motor not named keeps the device's."
            type: object
            additionalProperties: {type: string, description: "A model of resources/exo/motors.csv (e.g. XH540-W270)."}
            default: {shoulder_abduction: XH540-W270, shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270, elbow_flexion: XH540-W270, pro_sup: XM430-W350}
          motor_torques:
            description: "What the motors do while the muscles are solved. designed - they play the torques the device was designed to give on the task (exomuscle.exo.validation.design): the dynamic sizing's OCP (arm-only model with the device, exo.sizing.weights and ipopt, these motors, springs as the device has them) solved once per task on the validation's grid on the customised device, in results/exo/<study>/validation/<task>/design/ (controls.csv); the study's device was designed on inverse dynamics and validated with muscles (its chapter 6.3). A misaligned device of the sweep plays the aligned design, its torque-speed lines left out and stats.json's motor_torque_speed_usage_max giving how far the played torques exceed them. optimised - the motors are controls within their stall torques and torque-speed lines, priced by motor_weight, optimised with the muscles: they take whatever each muscle cost does not want and cancel any spurious load, so C then measures the cost and not the device."
            type: string
            enum: [designed, optimised]
            default: designed
          motor_weight:
            description: "p_A (N^-2 m^-2 s^-1) of the term p_A * integral |Q_A|^2 dt that makes the over-actuated motor torques unique (motor_torques optimised; with designed torques the term is a constant); the study's cost has no motor term, so it is small: at 1e-6 the motors carry the elbow torque (Cr's forces at 0 on a synthetic ES), at 1e-3 the user carries part of the device's weight (C above 100 %)."
            type: number
            exclusiveMinimum: 0
            default: 1.0e-6
          codegen:
            description: "Compile the validation NLP's point functions to C (shared compile cache), as every other OCP job; false evaluates them in CasADi's virtual machine. With the device coupled (device_kinematics) the compile is long; benchmarks/exo_point_functions.py counts what is compiled."
            type: boolean
            default: true
          device_kinematics:
            description: "How the rigid braces' device enters the NLP (the validation's solves and the misalignment sweep's rigid ones). prescribed - its kinematics solved once by Newton along the task (exo.device.prescribed): B, the device's inertia seen by the user (times the solved accelerations), its weight and velocity terms and the motors' transmission as task data, so a solve costs about the arm's; stats.json's prescription_error checks the solved motion against the prescription. coupled - its coordinates, rates and loop multipliers as NLP variables with the loop closed at every collocation point (exo.device.part), exact for any motion but an order of magnitude slower (benchmarks/exo_validation.py gives both). Compliant braces are always coupled."
            type: string
            enum: [prescribed, coupled]
            default: prescribed
      misalignment:
        description: "The study's misalignment hypothesis tested (beyond chapter 5.4; exomuscle.exo.misalignment): the validation's device with one group of its motorised axes moved off the anatomical axes they assist, each offset solved like the validation (its motors, motor_weight and weights) for each of `tasks` and `costs`, one job per (offset, task, cost) in results/exo/<study>/misalignment/<axis>/<offset>/<task>/<cost>/; the aligned point is the validation's own solve. results/exo/<study>/misalignment.csv, misalignment_vs_thesis.csv and results/figures/<study>/exo/misalignment.png. Target `snakemake exo_misalignment`."
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled:
            description: "Put the sweep in the default target with the validation (exo.validation.enabled): misalignment.csv, misalignment_vs_thesis.csv, the figure and its rows in the reproduction summary. Each offset costs one solve with the device per task, cost and brace model; with rigid braces and the device's kinematics prescribed (exo.validation.device_kinematics) that is about a validation solve, with compliant braces many times more (benchmarks/exo_validation.py --bushing)."
            type: boolean
            default: true
          tasks:
            description: The tasks swept, among exo.tasks; empty for all of exo.tasks.
            type: array
            items: {type: string, enum: [efe, es, zc, ar]}
            uniqueItems: true
            default: []
          costs:
            description: The muscle costs swept; empty for exo.validation.costs. Each needs amm-<cost> in forces.variants (its no-device reference). The default sweeps Crowninshield's alone, the cost the study's chapter 5 discusses first, to keep the sweep within the reproduction's budget.
            type: array
            items: {type: string, enum: [cr, fo, wen]}
            uniqueItems: true
            default: [cr]
          groups:
            description: The axis groups swept (names of `axes`), in this order.
            type: array
            items: {type: string}
            minItems: 1
            uniqueItems: true
            default: [elbow, shoulder]
          grid:
            description: "lines - the translations at zero rotation, then the rotations at zero translation; grid - every (translation, rotation) pair."
            type: string
            enum: [lines, grid]
            default: lines
          translation_mm:
            description: Translations of the group's axes (mm, along translation_direction); 0 is the aligned device.
            type: array
            items: {type: number, minimum: 0}
            minItems: 1
            default: [0, 10, 20]
          rotation_deg:
            description: Rotations of the group's axes (degrees, about rotation_axis, about each axis' anatomical pivot).
            type: array
            items: {type: number, minimum: 0}
            minItems: 1
            default: [0, 5, 10]
          axes:
            description: "The axis groups swept, by name (a folder name): roles (motorised axes moved together - elbow_flexion, pro_sup, shoulder_abduction, shoulder_flexion; the four-bar moves as a whole), translation_direction and rotation_axis (3-vectors in the thorax frame at the reference assembly, normalised). The defaults keep every passive joint in range on the default study's ES, ZC and AR at 20 mm and at 10 degrees (misalignment/<axis>/<offset>/assembly.csv says where an offset does not)."
            type: object
            minProperties: 1
            additionalProperties:
              description: One axis group - the motorised axes it moves and the direction and axis of its offsets.
              type: object
              additionalProperties: false
              required: [roles, translation_direction, rotation_axis]
              properties:
                roles:
                  description: The motorised axes moved together by the same offset.
                  type: array
                  items: {type: string, enum: [shoulder_abduction, shoulder_flexion, elbow_flexion, pro_sup]}
                  minItems: 1
                  uniqueItems: true
                translation_direction:
                  description: Direction of the translation (thorax frame at the reference assembly; any non-zero length).
                  type: array
                  items: {type: number}
                  minItems: 3
                  maxItems: 3
                rotation_axis:
                  description: Axis of the rotation (thorax frame at the reference assembly; any non-zero length), about each moved axis' anatomical pivot.
                  type: array
                  items: {type: number}
                  minItems: 3
                  maxItems: 3
            default:
              elbow: {roles: [elbow_flexion], translation_direction: [0.0, 1.0, 0.0], rotation_axis: [0.0, 1.0, 0.0]}
              shoulder: {roles: [shoulder_abduction, shoulder_flexion], translation_direction: [0.0, 1.0, 0.0], rotation_axis: [1.0, 0.0, 0.0]}
          codegen:
            description: "Compile each sweep solve's point functions to C, as exo.validation.codegen. Every offset is a new device and compiles anew, and still pays - on the default study's ES with Crowninshield (benchmarks/exo_validation.py) a compiled solve took 108 s to build and 50 s to solve, one in CasADi's virtual machine 36 s and 399 s."
            type: boolean
            default: true
          braces:
            description: "The brace models each offset is solved with - rigid (the body cuts of exo.device.loop) and bushing (compliant braces, exomuscle.exo.device.compliant, with exo.bushing's stiffness). The bushing solves go to results/exo/<study>/misalignment/bushing/<axis>/<offset>/<task>/<cost>/, the aligned one included, and their rows in misalignment.csv carry braces bushing - how much of the effect the rigid braces create."
            type: array
            items: {type: string, enum: [rigid, bushing]}
            minItems: 1
            uniqueItems: true
            default: [rigid]
          cross_starts:
            description: "With braces naming bushing, solve each compliant point again from every compliant solution of the points sharing a group with it (the aligned point shares every group; its own solution included) and keep the converged one of lowest objective (exomuscle.exo.device.compliant, ocp.strategies.best_of) - with soft braces the objective is flat across force sharings and one start lands in one of several optima. The kept solves go to results/exo/<study>/misalignment/bushing_crossed/<axis>/<offset>/<task>/<cost>/ and take the bushing rows of misalignment.csv; stats.json's started_from lists every start with its status, iterations and objective. Each start is one more warm-started solve - the aligned point has every point's solution as a start, an offset those of its group and the aligned one."
            type: boolean
            default: false
      bushing:
        description: "Compliant braces (exomuscle.exo.device.compliant) - each brace a linear six-degree-of-freedom bushing, as OpenSim's BushingForce, in the segment's frame (x anterior, y along the segment towards proximal, z lateral in the neutral pose). The default stiffness is the upper-arm physical human-exoskeleton interface of Schiebl et al. 2025 (Sensors 25(15) 4605, Appendix B.1, subject-group linear regressions, the mean of the two directions of each axis) - translation caudo-cranial (x in overhead postures) 3.2 and 4.2 N/mm, disto-proximal (y) 2.4 and 2.1, latero-medial (z) 3.5 and 2.8; rotation 0.18 and 0.19, 0.03 and 0.04, 0.22 and 0.20 N·m per degree. The forearm brace gets the same figures (no forearm measurement at hand). The deflection is quasi-static (exomuscle.exo.device.compliant says why), so the bushing has no damping."
        type: object
        additionalProperties: false
        default: {}
        properties:
          translational_stiffness_n_per_m:
            description: Translational stiffness along the segment frame's x, y, z (N/m).
            type: array
            items: {type: number, minimum: 0}
            minItems: 3
            maxItems: 3
            default: [3700.0, 2250.0, 3150.0]
          rotational_stiffness_nm_per_rad:
            description: Rotational stiffness about x, y, z (N·m/rad; of the rotation measure 2 tan(θ/2)·axis, which is the rotation vector for small rotations).
            type: array
            items: {type: number, minimum: 0}
            minItems: 3
            maxItems: 3
            default: [10.6, 2.0, 12.0]
          continuation:
            description: "Factors on the stiffness a compliant solve steps down through before the stiffness itself, in decreasing order, each > 1 (e.g. [100, 10] - 100 times, then 10 times, then exo.bushing's own). The first starts from the rigid braces' solution of the same problem, each next from the last one that converged (primal-dual). The stiffness is an NLP parameter, so the steps rebuild nothing. Empty - straight from the rigid braces' solution. config/README.md (exo.bushing) has what it changes."
            type: array
            items: {type: number, exclusiveMinimum: 1}
            default: [100.0, 10.0]
      sizing:
        description: "The dynamic sizing (Eq. 5.4-5.6, Table 5.1, exomuscle.exo.sizing): the arm-only model with the customised device, motor torques as controls and, in a trial that mounts springs, their stiffness, rest angle and gas-spring force as time-invariant decision variables; one job per trial (sizing/<trial>.json), then sizing.csv (one row per trial) and sizing_tasks.csv. Each of exo.tasks is solved on its own. Target `snakemake exo_sizing`."
        type: object
        additionalProperties: false
        default: {}
        properties:
          enabled:
            description: "Put the sizing in the default target (rule all) with the exo stage: sizing.csv, sizing_tasks.csv, the figure sizing.png and Table 5.1's rows in the reproduction summary. Off, it runs on demand (`snakemake exo_sizing`)."
            type: boolean
            default: true
          run:
            description: The trials to solve, by name (each a key of `trials`, with the bases it derives from).
            type: array
            items: {type: string}
            minItems: 1
            uniqueItems: true
            default: [control, a1, a2, a3, a4, a5, a6, a7, s1, s2]
          reference:
            description: The trial the others' user torques are compared with (the study's Control, the upper limb not supported); it must be in `run`.
            type: string
            default: control
          user_joints:
            description: The user's coordinates whose RMS torque the sizing must lower (the study's S.AA, S.FE, E.FE, F.PS).
            type: array
            items: {type: string}
            minItems: 1
            uniqueItems: true
            default: [shoulder_abduction, shoulder_flexion, elbow_flexion, pro_sup]
          weights:
            description: "Objective weights: p_T (tracking, m^-2 s^-1), p_Q (joint torques, N^-2 m^-2 s^-1) of Eq. 5.6 (the AOM's study weights by default) and p_A of the device part's motor-torque term (small: it only makes the over-actuated motor torques unique)."
            type: object
            additionalProperties: false
            default: {p_T: 6.3e+3, p_Q: 1.6e-5, p_A: 1.0e-9}
            properties:
              p_T: {description: "Weight of the tracking term T.", type: number, minimum: 0, default: 6.3e+3}
              p_Q: {description: "Weight of the joint-torque term Q.", type: number, minimum: 0, default: 1.6e-5}
              p_A: {description: "Weight of the motor-torque term.", type: number, minimum: 0, default: 1.0e-9}
          n_intervals:
            description: Collocation intervals of each task's OCP (Radau, degree 3).
            type: integer
            minimum: 1
            default: 20
          codegen:
            description: Compile the point functions to C (the OCP's compile cache). Off by default - each trial compiles its own device functions, minutes per trial (the Jacobian alone took 238 s); in CasADi's VM the solves are slower but start at once.
            type: boolean
            default: false
          device_kinematics:
            description: "How the device enters each trial's OCP (exomuscle.exo.sizing.solve): prescribed - its kinematics solved once along the task and the device as data channels of the user's equation, the free springs through a basis channel (exomuscle.exo.device.prescribed); coupled - its coordinates, rates and the loop's multipliers as NLP variables at every point (exomuscle.exo.device.part). tests/exo/test_exo_sizing.py checks that both find the same optimum."
            type: string
            enum: [prescribed, coupled]
            default: prescribed
          shared_springs:
            description: A trial that frees its springs solves every task in one NLP sharing them (one spring set, ocp.shared); false solves each task on its own (one optimum per task, then the selection's conservative choice).
            type: boolean
            default: true
          torque_weights:
            description: "The weight beta of each named user coordinate in Q = integral of sum beta Q_H^2 (Eq. 5.6; the others keep 1, as Eq. 4.5 has it), e.g. 0 on the shoulder girdle's five coordinates to price only the joints the device assists. Empty - the study's Q over every coordinate. config/README.md (exo.sizing) has what it changes."
            type: object
            additionalProperties: {description: "A coordinate's beta (dimensionless, 0 - left out of Q).", type: number, minimum: 0}
            default: {}
          ipopt:
            description: IPOPT options over the engine's defaults.
            additionalProperties: true
            type: object
            default: {tol: 1.0e-8, max_iter: 3000}
          spring_bounds:
            description: Bounds of the springs when a trial frees them.
            type: object
            additionalProperties: false
            default: {}
            properties:
              stiffness_nm_per_rad: {description: "[low, high] torsion-spring stiffness (N m/rad).", type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, default: [0.0, 10.0]}
              rest_angle_rad: {description: "[low, high] torsion-spring rest angle (rad).", type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [-3.1416, 3.1416]}
              gas_force_n: {description: "[low, high] tension gas-spring force (N).", type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2, default: [0.0, 300.0]}
          selection:
            description: "The sizing by selection (exo.sizing.selection): S1's springs, the smallest of the tasks' optima rounded down to a step (the rest angle to the nearest); S2's motors, the lightest catalogue model whose nominal torque and torque-speed line carry the demand by the margin."
            type: object
            additionalProperties: false
            default: {}
            properties:
              stiffness_step_nm_per_rad: {description: "Step of the available stiffnesses (N m/rad).", type: number, exclusiveMinimum: 0, default: 0.05}
              rest_angle_step_deg: {description: "Step of the rest angles (degrees).", type: number, exclusiveMinimum: 0, default: 1.0}
              force_step_n: {description: "Step of the available gas-spring forces (N).", type: number, exclusiveMinimum: 0, default: 5.0}
              motor_margin: {description: "Fraction by which a selected motor's nominal torque and torque-speed line must exceed the demand.", type: number, minimum: 0, default: 0.0}
          trials:
            description: "The design (Table 5.1), in order: each trial mounts `motors` (slot -> catalogue model; the study's -R3 names accepted; slots shoulder_abduction, shoulder_flexion_front, shoulder_flexion_rear, elbow_flexion, pro_sup) and `springs` (shoulder_abduction_spring, flexion_gas_spring, elbow_spring, free in the OCP), or derives both from an earlier trial `basis` with `select`: springs (S1) or motors (S2)."
            type: object
            default: {"control": {}, "a1": {"motors": {"pro_sup": "XC430-W150-R3"}}, "a2": {"motors": {"elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}}, "a3": {"motors": {"elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}, "springs": ["elbow_spring"]}, "a4": {"motors": {"shoulder_flexion_front": "XH540-W270", "shoulder_flexion_rear": "XH540-W270", "elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}, "springs": ["elbow_spring"]}, "a5": {"motors": {"shoulder_flexion_front": "XH540-W270", "shoulder_flexion_rear": "XH540-W270", "elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}, "springs": ["flexion_gas_spring", "elbow_spring"]}, "a6": {"motors": {"shoulder_abduction": "XH540-W270", "shoulder_flexion_front": "XH540-W270", "shoulder_flexion_rear": "XH540-W270", "elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}, "springs": ["flexion_gas_spring", "elbow_spring"]}, "a7": {"motors": {"shoulder_abduction": "XH540-W270", "shoulder_flexion_front": "XH540-W270", "shoulder_flexion_rear": "XH540-W270", "elbow_flexion": "XH540-W270", "pro_sup": "XM430-W350-R3"}, "springs": ["shoulder_abduction_spring", "flexion_gas_spring", "elbow_spring"]}, "s1": {"select": "springs", "basis": "a7"}, "s2": {"select": "motors", "basis": "s1"}}
            additionalProperties:
              type: object
              additionalProperties: false
              description: One trial.
              properties:
                motors: {description: "Motor slot -> catalogue model.", type: object, additionalProperties: {type: string, description: "A catalogue model (resources/exo/motors.csv)."}}
                springs: {description: "Springs mounted (free decision variables).", type: array, items: {type: string}, uniqueItems: true}
                select: {description: "none, springs (S1) or motors (S2).", type: string, enum: [none, springs, motors]}
                basis: {description: "The trial a derived trial selects from.", type: string}

# --- shared shapes ---------------------------------------------------------------------------------------
$defs:
  segment_point:
    description: A point fixed to a segment of the model, in its unscaled bone frame (m; x anterior, y superior, z lateral), as the marker sets give their priors.
    type: object
    additionalProperties: false
    required: [segment, position]
    properties:
      segment: {description: The body it is fixed to., type: string, enum: [thorax, clavicle, scapula, humerus, ulna, radius, hand]}
      position: {description: Its position in the body's unscaled frame (m)., type: array, items: {type: number}, minItems: 3, maxItems: 3}
  desirability:
    description: Desirability of one response to minimise.
    type: object
    additionalProperties: false
    properties:
      low: {description: "At or below: desirability 1 (null: the design's minimum).", type: [number, "null"], default: null}
      high: {description: "At or above: desirability 0 (null: the design's maximum).", type: [number, "null"], default: null}
      shape: {description: Shape exponent s of ((high - y)/(high - low))^s., type: number, exclusiveMinimum: 0, default: 1.0}
      weight: {description: Exponent of this response in the weighted geometric mean., type: number, exclusiveMinimum: 0, default: 1.0}
      target: {description: "A value good enough that anything below it is as good (low never falls below it; a response whose every run meets it is fully desirable everywhere; a verification that predicts and solves it at or below the target agrees whatever the RSD). Absent or null for none.", type: [number, "null"], exclusiveMinimum: 0}
  scale:
    description: The scale a response's quadratic model is fitted on.
    type: string
    enum: [log10, linear, auto]
  weight_range:
    description: "[low, high] of an objective weight, low < high."
    type: array
    items: {type: number, exclusiveMinimum: 0}
    minItems: 2
    maxItems: 2
  axis_offset:
    description: How far a motorised axis sits from the anatomical one, at the reference assembly.
    type: object
    additionalProperties: false
    properties:
      translation_m: {description: "Translation of the axis line (m), thorax-frame directions.", type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}
      rotation_deg: {description: "Rotation vector of its direction (degrees) about the anatomical axis point.", type: array, items: {type: number}, minItems: 3, maxItems: 3, default: [0.0, 0.0, 0.0]}
  task:
    description: A study task identifier.
    type: string
    enum: [efe, es, zc, ar]
  window:
    description: "Time window [t0, t1] of the recording to use, in seconds from its start (t1 > t0 >= 0)."
    type: array
    prefixItems:
      - {type: number, minimum: 0, description: Start of the window in seconds.}
      - {type: number, minimum: 0, description: End of the window in seconds.}
    minItems: 2
    maxItems: 2
  markerset:
    description: "A marker set: a committed stem (letters, digits, _ and -) or a path ending in .yaml or .yml (relative to data_root, or absolute), validated by exomuscle.recordings.markerset.load_markerset."
    type: string
    pattern: ^([A-Za-z0-9_-]+|.+[.]ya?ml)$
  units:
    description: Length unit of the marker coordinates in the file, overriding the unit the file declares.
    type: string
    enum: [mm, cm, m]
  trial:
    description: One recorded trial under data_root.
    type: object
    additionalProperties: false
    required: [file]
    properties:
      file:
        description: Path of the recording, relative to data_root.
        type: string
        minLength: 1
      window_s:
        $ref: "#/$defs/window"
        description: "Part of the recording to use, [t0, t1] in seconds (the whole recording when absent)."
  recorded_subject:
    description: One recorded subject of the real-data study.
    type: object
    additionalProperties: false
    required: [sex, mass_kg, height_m, markerset, static]
    properties:
      sex:
        description: Sex of the subject, which selects the anthropometric table for segment masses and inertias.
        type: string
        enum: [male, female]
      mass_kg:
        description: Body mass of the subject in kilograms.
        type: number
        minimum: 20
        maximum: 250
      height_m:
        description: Standing height of the subject in metres.
        type: number
        minimum: 1.0
        maximum: 2.5
      age_y:
        description: Age of the subject in years (optional, informative).
        type: number
        minimum: 0
        maximum: 120
      markerset:
        $ref: "#/$defs/markerset"
        description: "Marker set of the subject's recordings: the stem of a committed resources/markersets/<stem>.yaml, or a marker-set file of your own (beside your recordings) named by a path ending in .yaml or .yml, relative to data_root or absolute; checked at start-up like the committed ones."
      static:
        $ref: "#/$defs/trial"
        description: Static trial that defines the anatomical frames and scales the model.
      functional:
        $ref: "#/$defs/trial"
        description: Functional trial (joint range-of-motion movements) for the SCoRE and SARA fits (optional).
      units:
        $ref: "#/$defs/units"
        description: Length unit of the static and functional recordings' coordinates (mm, cm or m), overriding the file's.
      note:
        description: Free text on the subject or its recordings (provenance, caveats).
        type: string
  task_recording:
    description: The recording of one study task.
    type: object
    additionalProperties: false
    required: [subject, file]
    properties:
      subject:
        description: Identifier of the subject who performed it, a key of recordings.files.subjects.
        type: string
        pattern: ^[A-Za-z0-9_-]+$
      file:
        description: Path of the recording, relative to data_root.
        type: string
        minLength: 1
      window_s:
        $ref: "#/$defs/window"
        description: "Part of the recording to use, [t0, t1] in seconds (the whole recording when absent)."
      units:
        $ref: "#/$defs/units"
        description: Length unit of this recording's coordinates (mm, cm or m), overriding the file's.
      substitute_for:
        description: Why this recording stands in for the study task when it is a different movement (e.g. no public zip-your-coat recording exists).
        type: string
      published:
        description: Joint angles the data authors published with the recording, to compare our identification against (optional).
        type: object
        additionalProperties: false
        required: [file, format]
        properties:
          file:
            description: Path of the published angles file, relative to data_root.
            type: string
            minLength: 1
          format:
            description: "Format of the published angles file: biorbd_q (biorbd IK output, rad and m, one row per DoF) or adl_angles (UE ADL database angles CSV, degrees)."
            type: string
            enum: [biorbd_q, adl_angles]
