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
            description: Marker set placed on the model, the file name stem of resources/markersets/<markerset>.yaml.
            type: string
            pattern: ^[A-Za-z0-9_-]+$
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

# --- shared shapes ---------------------------------------------------------------------------------------
$defs:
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
        description: Marker set of the subject's recordings, the file name stem of resources/markersets/<markerset>.yaml.
        type: string
        pattern: ^[A-Za-z0-9_-]+$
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
      reference:
        description: Joint angles published with the recording, to compare our identification against (optional).
        type: object
        additionalProperties: false
        required: [file, format]
        properties:
          file:
            description: Path of the reference angles file, relative to data_root.
            type: string
            minLength: 1
          format:
            description: "Format of the reference file: biorbd_q (biorbd IK output, rad and m, one row per DoF) or adl_angles (UE ADL database angles CSV, degrees)."
            type: string
            enum: [biorbd_q, adl_angles]
