# The default study: synthetic recordings of the study's subject and four tasks (runs offline, no data needed).
# Every key is documented in config/schema.yaml and config/README.md; the schema is enforced at start-up.
study: synthetic
data_root: ../shared

subject:
  id: s01
  sex: male
  age_y: 25
  mass_kg: 90.0
  height_m: 1.93

tasks: [efe, es, zc, ar]

recordings:
  source: synthetic
  lab_up_axis: z
  synthetic:
    seed: 2026
    rate_hz: 100.0
    markerset: study_29
    noise_mm: 1.0
    landmark_error_mm: 1.0
    placement_error_mm: 5.0
    soft_tissue_artefact_mm: 0.0
    thorax_sway_deg: 2.0

kinematics:
  calibration:
    scaling: static
    glenohumeral_centre: score
    elbow_axis: model
    relocate_markers: true
  ik:
    max_gap_frames: 10
    max_iterations: 100
    tolerance: 1.0e-10
    marker_weights: {}
  filter:
    cutoff_hz: 6.0
    order: 4

dynamics:
  gravity_m_s2: 9.81

muscles:
  variant: corrected
  conditional_switch_deg: 2.0
  validation:
    variants: [printed, corrected, wrapped]
    elbow_range_deg: [0, 130]
    step_deg: 1.0

ocp:
  n_intervals: 50
  degree: 3
  controls: collocation
  force_rate_weight: 1.0e-3
  force_rate_order: 2
  initial_forces: floor
  points_per_job: 4
  beta_elbow: 1000.0
  generalised_forces:
    pricing: study
    reserves: [elbow_flexion]
    optimal_force_nm: {reserve: 0.01, residual: 1.0}
    coordinates: {}
  wen:
    epsilon: 1.0e+6
    torque: inverse_dynamics
    hessian: convex
  bounds:
    velocity_rad_s: 20.0
    torque_nm: 500.0
  ipopt:
    tol: 1.0e-6
    max_iter: 3000
    mumps_scaling: 0
    mumps_pivot_order: 0
  study_weights:
    task: efe
    aom: {p_T: 6.3e+3, p_Q: 1.6e-5, p_Mu: 0.0}
    amm-cr: {p_T: 7.3e+3, p_Q: 1.5e-5, p_Mu: 8.9e-9}
    amm-fo: {p_T: 7.8e+3, p_Q: 4.1e-5, p_Mu: 8.0e-4}
    amm-wen: {p_T: 6.8e+3, p_Q: 3.4e-5, p_Mu: 9.9e-9}

rsm:
  task: efe
  parametrisation: [weights, ratio]
  n_center: 5
  max_iterations: 6
  coding: linear
  desirability:
    threshold: 0.9
    scope: space
    responses:
      rmse_traj_mm: {low: null, high: null, shape: 1.0, weight: 1.0}
      iter: {low: null, high: null, shape: 1.0, weight: 1.0}
      rrmse_q_pct: {low: null, high: null, shape: 1.0, weight: 1.0}
      # how the forces share the joints' torque (muscles.sharing), each against its target (config/README.md)
      antagonist_share_pct: {low: null, high: null, shape: 1.0, weight: 1.0, target: 5.0}
      residual_muscle_share_pct: {low: null, high: null, shape: 1.0, weight: 1.0, target: 20.0}
      peak_activation: {low: null, high: null, shape: 1.0, weight: 1.0, target: 0.6}
      reserve_peak_share_pct: {low: null, high: null, shape: 1.0, weight: 1.0, target: 10.0}
  step1:
    p_T: [1.0, 1.0e+2]
    p_Q: [1.0e-6, 1.0e-4]
  step2:
    costs: [cr, fo, wen]
    design: fcd
    compare_box_behnken: true
    pmu_search: {first_exponent: -12, last_exponent: 3}
  ratio:
    p_T: 1.0e+3
    r_Q: [-8.0, -4.0]
    levels: 5
    scales: {rmse_traj_mm: log10, iter: auto, rrmse_q_pct: log10, antagonist_share_pct: auto,
             residual_muscle_share_pct: auto, peak_activation: auto, reserve_peak_share_pct: auto}
    targets: {rmse_traj_mm: 0.1, iter: null, rrmse_q_pct: 1.0}
    indifference_pct: {rmse_traj_mm: null, iter: 20.0, rrmse_q_pct: null}
    pmu_search: predicted
    limits: {r_Q: [-12.0, 2.0], r_Mu: [-20.0, 2.0]}
    narrow_to_decades: 1.0

plausibility:                     # stated checks every functional-task solve must pass (config/README.md)
  rrmse_q_pct: {max: 15.0}
  antagonist_share_pct: {max: 5.0, costs: [cr]}
  peak_activation: {max: 0.6, tasks: [es, zc, ar]}
  reserve_peak_share_pct: {max: 10.0}
  residual_muscle_share_pct: {max: 20.0}

forces:
  enabled: true
  weights: ratio
  variants: [aom, amm-cr, amm-fo, amm-wen]

emg:
  enabled: false            # the default study has no EMG; config/public_data.yaml enables it
  recording:
    subject: Daphnee
    file: motion/pyomeca_box_lift/markers_analogs.c3d
    window_s: [1.56, 4.05]
  channels: {biceps: Biceps, triceps: Triceps}
  envelope:
    band_low_hz: 20.0
    band_high_hz: 450.0
    band_order: 4
    lowpass_hz: 6.0
    lowpass_order: 4
    nyquist_fraction: 0.95
    reference: null
  onoff: {threshold: 0.5, min_duration_s: 0.05, min_gap_s: 0.05}
  cocontraction_threshold: 0.2
  silent_fraction: 0.01
  max_lag_s: 0.3
  hand_loads_kg: [0.0, 1.5, 3.0, 6.0]
  grip_markers: [INDEX, LASTC]
  costs: [cr, fo, wen]
  weights: forces
  tracking: torque_scaled

report:
  dpi: 120

ga:
  enabled: true
  task: efe
  variant: aom
  runner:
    kind: pool
    threads: 2
    dask: {address: null, slurm: null}
  search:
    bounds: {p_T: [1.0, 1.0e+9], p_Q: [1.0e-6, 1.0]}
    space: log10
    fixed_weights: {}
    pop_size: 20
    max_generations: 200
    stall_generations: 50
    function_tolerance: 1.0e-4
    stall_average: geometric
    pareto_fraction: 0.35
    crossover: intermediate
    crossover_ratio: 1.0
    crossover_fraction: 0.8
    mutation: adaptive_feasible
    mating: gamultiobj
    termination: gamultiobj
    tournament_size: 2
    seed: 1
    penalty_fraction: 0.1
    penalty_minimum: 1.0
    hv_reference: null

moco:
  enabled: true
  task: efe
  variant: amm-cr
  mesh_intervals: 50
  convergence_tolerance: 1.0e-6
  constraint_tolerance: 1.0e-6
  max_iterations: 3000
  min_control: 0.0
  gravity: thorax_mean
  reserves:
    pricing: ours
    optimal_force_nm: 100.0
    coordinates: {elbow_flexion: 1.0}
  compare: [elbow_flexion, shoulder_flexion, pro_sup]

exo:
  enabled: true
  tasks: [es, zc, ar]
  flexion_drive: four_bar
  alignment: {}
  initial_dimensions_m: {}
  customisation:
    p_loop: 10000.0
    p_dist: 1.0
    alpha: [1.0, 1.0, 1.0, 1.0, 1.0, 5.0, 5.0, 1.0]
    regularisation: 1.0e-3
    frames_per_task: 12
    dimension_bounds: [0.5, 2.0]
    fixed: [upper_arm_brace_distance, forearm_brace_distance]
    yaw_reach_margin_m: 0.005
    yaw_reach_fraction: 0.95
    clearance_m: 0.002
    gas_spring_length_m: [0.09, 0.16]
    landmarks: {c7: C7, ts: SCAP_TS}
    volumes:
      torso_half_width_ratio: 0.80
      shoulder_radius_ratio: 0.17
      upper_arm_radius_ratio: 0.13
      elbow_radius_ratio: 0.15
      forearm_radius_ratio: 0.14
      link_radius_m: 0.012
      motor_radius_m: 0.025
    smoothing_m: 1.0e-5
    continuity_joints: [girdle_yaw_1, girdle_yaw_2, girdle_yaw_3]
    continuity_max_step_rad: 0.5
    brace_error_max_m: 0.0057
    refinement_rounds: 3
    ipopt: {tol: 1.0e-8, max_iter: 3000}
  figure:
    frames_per_task: 3
  users: {}
  validation:
    enabled: true
    tasks: []
    costs: [cr, fo, wen]
    motors: {shoulder_abduction: XH540-W270, shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270,
             elbow_flexion: XH540-W270, pro_sup: XM430-W350}
    motor_torques: designed
    motor_weight: 1.0e-6
    codegen: true
    device_kinematics: prescribed
  misalignment:
    enabled: true
    tasks: []
    costs: [cr]
    groups: [elbow, shoulder]
    grid: lines
    translation_mm: [0, 10, 20]
    rotation_deg: [0, 5, 10]
    axes:
      elbow: {roles: [elbow_flexion], translation_direction: [0.0, 1.0, 0.0], rotation_axis: [0.0, 1.0, 0.0]}
      shoulder: {roles: [shoulder_abduction, shoulder_flexion], translation_direction: [0.0, 1.0, 0.0],
                 rotation_axis: [1.0, 0.0, 0.0]}
    braces: [rigid]
    cross_starts: false
    codegen: true
  bushing:
    translational_stiffness_n_per_m: [3700.0, 2250.0, 3150.0]
    rotational_stiffness_nm_per_rad: [10.6, 2.0, 12.0]
    continuation: [100.0, 10.0]
  sizing:
    enabled: true
    run: [control, a1, a2, a3, a4, a5, a6, a7, s1, s2]
    reference: control
    user_joints: [shoulder_abduction, shoulder_flexion, elbow_flexion, pro_sup]
    weights: {p_T: 6.3e+3, p_Q: 1.6e-5, p_A: 1.0e-9}
    n_intervals: 20
    codegen: false
    device_kinematics: prescribed
    shared_springs: true
    torque_weights: {}
    ipopt: {tol: 1.0e-8, max_iter: 3000}
    spring_bounds: {stiffness_nm_per_rad: [0.0, 10.0], rest_angle_rad: [-3.1416, 3.1416], gas_force_n: [0.0, 300.0]}
    selection: {stiffness_step_nm_per_rad: 0.05, rest_angle_step_deg: 1.0, force_step_n: 5.0, motor_margin: 0.0}
    trials:
      control: {}
      a1: {motors: {pro_sup: XC430-W150-R3}}
      a2: {motors: {elbow_flexion: XH540-W270, pro_sup: XM430-W350-R3}}
      a3: {motors: {elbow_flexion: XH540-W270, pro_sup: XM430-W350-R3}, springs: [elbow_spring]}
      a4:
        motors: {shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270, elbow_flexion: XH540-W270,
                 pro_sup: XM430-W350-R3}
        springs: [elbow_spring]
      a5:
        motors: {shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270, elbow_flexion: XH540-W270,
                 pro_sup: XM430-W350-R3}
        springs: [flexion_gas_spring, elbow_spring]
      a6:
        motors: {shoulder_abduction: XH540-W270, shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270,
                 elbow_flexion: XH540-W270, pro_sup: XM430-W350-R3}
        springs: [flexion_gas_spring, elbow_spring]
      a7:
        motors: {shoulder_abduction: XH540-W270, shoulder_flexion_front: XH540-W270, shoulder_flexion_rear: XH540-W270,
                 elbow_flexion: XH540-W270, pro_sup: XM430-W350-R3}
        springs: [shoulder_abduction_spring, flexion_gas_spring, elbow_spring]
      s1: {select: springs, basis: a7}
      s2: {select: motors, basis: s1}
