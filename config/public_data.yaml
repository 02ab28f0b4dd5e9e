# The real-data study: the four tasks identified on public recordings (motion/ under data_root; see each
# folder's README.md). Merged over config/config.yaml by Snakemake:
#   snakemake --cores 2 --configfile config/public_data.yaml        (results under results/*/public/)
# Every key is documented in config/schema.yaml and config/README.md.
study: public
data_root: ../shared

tasks: [efe, es, zc, ar]

recordings:
  source: files
  lab_up_axis: z            # Vicon: z up in both datasets (C7 above T10; ADL007 acromia above STRN)
  files:
    subjects:
      martin:
        # No anthropometrics in the repository: a 50th-percentile adult male (the Holzbaur model's reference
        # subject) is assumed. The segments are scaled from the static trial, so height only seeds the fit;
        # mass sets the de Leva inertia and is the main uncertainty of the torques.
        sex: male
        mass_kg: 75.0
        height_m: 1.75
        markerset: wu_bioptim
        static: {file: motion/bioptim_exo_wu_adl/martin_statique.c3d, window_s: [0.0, 2.2]}
        note: >-
          Static pose 0-2.2 s (the arm moves after 2.3 s). No functional trial: the rest of martin_dynamique has
          shoulder movements for SCoRE, but calibration also runs SARA whenever a functional trial is given and
          SARA needs three ulna markers (Martin has ULNA only, no ELB), so the glenohumeral centre and the elbow
          axis are the scaled model's (kinematics.calibration). Measured with SARA bypassed, SCoRE puts the centre
          10-28 mm from the scaled model's (depending on the window of martin_dynamique) and does not lower the
          E.FE marker residual (13.5-14.4 mm against 13.1 mm).
      SLT_RD:
        # No static trial and no anthropometrics in the repository. Calibration uses the quietest window of its
        # eat trial with a mid-range pose (elbow about 95 deg, markers within 5 mm of their mean over 0.2 s), and
        # the segments are still scaled from the landmarks (all 22 are visible there); the same 50th-percentile
        # male as for martin is assumed for mass and height.
        sex: male
        mass_kg: 75.0
        height_m: 1.75
        markerset: wu_bioptim
        static: {file: motion/bioptim_exo_wu_adl/F0_manger_05.c3d, window_s: [1.84, 2.03]}
        note: >-
          Static window taken from the eat trial F0_manger_05 (spoon loading, forearm on the table side). Quieter
          windows exist with the hand at the mouth or on the head (F0_boire_05 3.60-3.79 s, F0_tete_05
          2.23-2.42 s, 2-3 mm) but with the elbow flexed to 130-135 deg, an end of the tasks' range.
      ADL007:
        sex: male
        age_y: 29
        mass_kg: 68.0
        height_m: 1.67
        markerset: adl_freitas
        static: {file: motion/ue_adldatabase_ADL007/ADL007_static.csv}
        note: >-
          ADLinfo: male, 29 y, 1.67 m, 68 kg, right-handed, upper arm 315 mm, forearm 250 mm. Cluster markers;
          the anatomical landmarks exist in the static trial only. Thorax frame from STRN and the laboratory
          axes (see resources/markersets/adl_freitas.yaml). No ulna cluster, so no SARA.
      Daphnee:
        # The box lift with EMG (motion/pyomeca_box_lift, emg below): no static trial and no anthropometrics.
        sex: female
        mass_kg: 62.0
        height_m: 1.63
        markerset: pyomeca_box_lift
        static: {file: motion/pyomeca_box_lift/markers_analogs.c3d, window_s: [0.0, 0.3]}
        note: >-
          No static trial and no anthropometrics; the rest window before the reach (arm hanging, every marker seen
          and within 2 mm of its mean) stands in; a 50th-percentile adult female is assumed.
    tasks:
      efe:
        subject: martin
        file: motion/bioptim_exo_wu_adl/martin_dynamique.c3d
        window_s: [2.45, 5.15]   # the one elbow flexion-extension cycle, rest to rest (31 -> 124 -> 28 deg)
      es:
        subject: SLT_RD
        file: motion/bioptim_exo_wu_adl/F0_manger_05.c3d
        published: {file: motion/bioptim_exo_wu_adl/WU_INVERSE_KINEMATICS_F0_manger_05_q.txt, format: biorbd_q}
      zc:
        subject: SLT_RD
        file: motion/bioptim_exo_wu_adl/F0_boire_05.c3d
        substitute_for: >-
          No public zip-your-coat recording exists. Drinking from a cup (hand to mouth, F0_boire_05, subject
          SLT_RD) stands in: as in zipping, the hand rises in front of the trunk along its midline up to the chin
          while the elbow flexes from about 40 to 130 deg and back, an elbow-dominated movement like the study's
          ZC, whose torques it describes as close to E.FE's. It differs by the cup grasp, the pause and tilt at the
          mouth, no pull on a zipper, and a start from the table rather than the waist. Reach across (ADL007AR1)
          was rejected: its elbow extends (about 5-53 deg) in a horizontal adduction at table height.
        published: {file: motion/bioptim_exo_wu_adl/WU_INVERSE_KINEMATICS_F0_boire_05_q.txt, format: biorbd_q}
      ar:
        subject: ADL007
        file: motion/ue_adldatabase_ADL007/ADL007FR1.csv
        published: {file: motion/ue_adldatabase_ADL007/ADL007FR1angles.csv, format: adl_angles}

kinematics:
  calibration:
    scaling: static
    glenohumeral_centre: model   # no subject has a usable functional trial (see the subjects' notes)
    elbow_axis: model
    relocate_markers: true

# Beyond the study: the box lift's muscle forces against its biceps and triceps EMG (config/README.md, `emg`,
# says why each value).
emg:
  enabled: true
  recording:
    subject: Daphnee
    file: motion/pyomeca_box_lift/markers_analogs.c3d
    window_s: [1.56, 4.05]      # box drawn in, lifted, pushed onto the higher shelf, released
  channels: {biceps: Biceps, triceps: Triceps}   # Biceps.EMG4, Triceps.EMG5 (V, 2000 Hz)
  envelope: {band_low_hz: 20.0, band_high_hz: 450.0, lowpass_hz: 6.0}
  onoff: {threshold: 0.5, min_duration_s: 0.05, min_gap_s: 0.05}
  cocontraction_threshold: 0.2
  max_lag_s: 0.3
  hand_loads_kg: [0.0, 1.5, 3.0, 6.0]   # bare arm; half of a 6-kg box shared by both hands is 3 kg
  grip_markers: [INDEX, LASTC]
  costs: [cr, fo, wen]
  weights: forces               # forces.weights: the calibration's optimum

# The exoskeleton is customised on one subject: ES and ZC are SLT_RD's recordings, AR is ADL007's, so the device is
# fitted over ES and ZC (exo.tasks; mixing subjects stops with an error naming both models). The wu_bioptim files'
# SCAP_AA sits at the trigonum spinae (resources/markersets/wu_bioptim.yaml says why): the shoulder distances use it.
# AR is validated with the device refitted to ADL007 (results/exo/public/users/ADL007/). The adl_freitas set has no
# C7 and no scapular landmark, so its C7 and TS are study_29's priors in the unscaled thorax and scapula frames,
# scaled with ADL007's bones: the thorax frame is placed by STRN at study_29's MAN prior (adl_freitas.yaml), so C7
# sits 130 mm behind and 55 mm above the sternal notch, as on the generic model.
exo:
  tasks: [es, zc]
  customisation: {landmarks: {c7: C7, ts: SCAP_AA}}
  users:
    ADL007:
      landmarks:
        c7: {segment: thorax, position: [-0.120, 0.050, 0.000]}
        ts: {segment: scapula, position: [-0.070, -0.010, -0.090]}
  validation: {tasks: [es, zc, ar]}
