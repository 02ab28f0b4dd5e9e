# Marker set of the UE ADL database (motion/ue_adldatabase_ADL007; Freitas & Scholz 2009 clusters), right arm.
# Same conventions as study_29.yaml: position is the marker in the *unscaled* Holzbaur/MoBL bone frame of its
# segment (m; x anterior, y superior, z lateral), a prior that calibration replaces by where the static trial saw
# the marker. Only landmarks drive the static pose and scale fit.
#
# Segments and priors:
#  - Four-marker clusters are technical markers (landmark: false, approximate priors that drive nothing):
#    RSHO1-4 on the acromion (scapula), RUAR1-4 on the upper arm (humerus), RLAR1-4 on the distal forearm
#    (radius, whose rotation the distal forearm skin follows; on the ulna instead, the FR1 residual drops from
#    18.4 to 15.7 mm but pronation, left to the hand cluster, spans 49 deg in ADL007DR1 against the authors' 24),
#    RHAN1-4 on the dorsum of the hand. No cluster sits on the ulna, so SARA cannot run.
#  - Landmarks seen in the static trial only (100 % missing in the movement trials, by design): RGTH (greater
#    tubercle, prior 4 cm lateral and 1 cm anterior of the humeral head centre, beside MoBL's rotator-cuff
#    insertions), RLEP/RMEP (epicondyles, study_29 EPI_lat/EPI_med), RSPR and RSPU (radial and ulnar styloids,
#    wu_bioptim RADIUS and ULNA, which put pro_sup = 0 at the neutral forearm as MoBL does) and RFB (finger base,
#    meaning undocumented; 95 mm distal of the styloids in ADL007_static, taken as the third metacarpal head,
#    between wu_bioptim's MET2 and MET5). They are required: false so the movement trials pass.
#  - Thorax: the set has no C7/T8/xiphoid marker, only STRN (sternal notch: 57 mm anterior of and 25 mm below the
#    acromion-cluster midpoint in ADL007FR1; prior of study_29 MAN). The thorax frame is STRN plus two virtual
#    points 10 cm above it and 10 cm to the subject's right along the laboratory axes (z up, x to the right, the
#    subject facing +y): the trunk is assumed upright, facing the laboratory's y axis and not rotating, which the
#    forward-reach instructions ask for ("without trunk motion"). Measured cost in ADL007FR1: a rigid fit of
#    STRN + the contralateral acromion cluster rotates by at most 3.2 deg and the STRN->LSHO heading by 3.6 deg
#    (real trunk rotation plus skin motion); at rest the acromion line is 0.2 deg off the lab x axis in yaw and
#    2.8 deg in roll. That error goes into the shoulder girdle and glenohumeral angles; elbow flexion and
#    pronation are relative angles and unaffected. Rejected alternatives: the contralateral (LSHO) cluster as a
#    thorax cluster, because the static trial has both arms raised forward and the acromion clusters turn by
#    22-31 deg (centroids shift 22-41 mm) between it and the movement trials' rest pose; STRN + both acromion
#    centroids, because the right acromion moves with the reaching arm (6-15 deg of apparent trunk rotation in
#    FR1, AR1, DR1 and CR1).
#    The virtual points are exact constructions, so the thorax scale comes out 1 (it only moves the
#    sternoclavicular joint, by about 1 mm).
name: adl_freitas
markers:
  STRN:       {segment: thorax,  position: [0.010, -0.005, 0.000],    required: true,  landmark: true}
  STRN_UP:    {segment: thorax,  position: [0.010, 0.095, 0.000],     required: true,  landmark: false}
  STRN_RIGHT: {segment: thorax,  position: [0.010, -0.005, 0.100],    required: true,  landmark: false}
  RSHO1:      {segment: scapula, position: [-0.020, 0.025, 0.000],    required: true,  landmark: false}
  RSHO2:      {segment: scapula, position: [-0.020, 0.025, 0.040],    required: true,  landmark: false}
  RSHO3:      {segment: scapula, position: [0.020, 0.025, 0.040],     required: true,  landmark: false}
  RSHO4:      {segment: scapula, position: [0.020, 0.025, 0.000],     required: true,  landmark: false}
  RGTH:       {segment: humerus, position: [0.010, 0.000, 0.040],     required: false, landmark: true}
  RUAR1:      {segment: humerus, position: [0.020, -0.120, 0.040],    required: true,  landmark: false}
  RUAR2:      {segment: humerus, position: [-0.020, -0.120, 0.040],   required: true,  landmark: false}
  RUAR3:      {segment: humerus, position: [-0.020, -0.180, 0.040],   required: true,  landmark: false}
  RUAR4:      {segment: humerus, position: [0.020, -0.180, 0.040],    required: true,  landmark: false}
  RLEP:       {segment: humerus, position: [0.0078, -0.2891, 0.0226], required: false, landmark: true}
  RMEP:       {segment: humerus, position: [0.0041, -0.2919, -0.0522], required: false, landmark: true}
  RSPU:       {segment: ulna,    position: [0.0090, -0.2383, 0.0659], required: false, landmark: true}
  RLAR1:      {segment: radius,  position: [-0.030, -0.120, 0.050],   required: true,  landmark: false}
  RLAR2:      {segment: radius,  position: [-0.030, -0.120, 0.010],   required: true,  landmark: false}
  RLAR3:      {segment: radius,  position: [-0.030, -0.200, 0.010],   required: true,  landmark: false}
  RLAR4:      {segment: radius,  position: [-0.030, -0.200, 0.050],   required: true,  landmark: false}
  RSPR:       {segment: radius,  position: [0.0625, -0.2392, 0.0183], required: false, landmark: true}
  RHAN1:      {segment: hand,    position: [-0.025, -0.030, 0.015],   required: true,  landmark: false}
  RHAN2:      {segment: hand,    position: [-0.025, -0.030, -0.015],  required: true,  landmark: false}
  RHAN3:      {segment: hand,    position: [-0.025, -0.060, -0.015],  required: true,  landmark: false}
  RHAN4:      {segment: hand,    position: [-0.025, -0.060, 0.015],   required: true,  landmark: false}
  RFB:        {segment: hand,    position: [-0.006, -0.070, 0.025],   required: false, landmark: true}

# Constructed markers (exomuscle.markerset.virtual_markers): the mean of `mean_of` plus a fixed offset in the
# recording's laboratory frame, in metres.
virtual:
  STRN_UP:    {mean_of: [STRN], offset_m: [0.0, 0.0, 0.10]}
  STRN_RIGHT: {mean_of: [STRN], offset_m: [0.10, 0.0, 0.0]}

# Recorded but deliberately not used: thumb and fingertip (the fingers move on the hand; the model has no finger
# joints) and the whole left side (the study models the right arm; see the thorax note for LSHO).
ignored: [RTHUM, RFTP, LSHO1, LSHO2, LSHO3, LSHO4, LUAR1, LUAR2, LUAR3, LUAR4, LLAR1, LLAR2, LLAR3, LLAR4,
          LHAN1, LHAN2, LHAN3, LHAN4, LFTP, LGTH, LLEP, LMEP, LSPR, LSPU, LFB, LTHUM]
