# Marker set of the public box-lift recording (motion/pyomeca_box_lift/markers_analogs.c3d: subject "Daphnee:",
# the S2M "EpauleDroiteStatique" set, right arm; IRSST manual-handling project), with biceps and triceps EMG.
# Same conventions as study_29.yaml: position is the marker in the *unscaled* Holzbaur/MoBL bone frame of its
# segment (m; x anterior, y superior, z lateral), a prior that calibration replaces by where the static window
# saw the marker. Only landmarks drive the static pose and scale fit; technical markers have rough priors
# (placed from their names and their distances to the landmarks in the rest window 0-0.3 s) that drive nothing.
#
# Segments (the file's own names; the S2M model of this set puts LARM* on the proximal forearm segment, which
# flexes only, and STYLr, STYLr_up, WRIST on the distal one, which pronates):
#  - Thorax: STER (sternal notch), XIPH, T1, T10, all landmarks. The generic priors of study_29 (MAN, XYP, C7, T10)
#    do not fit this subject: here T1 is 17 cm behind STER (13 cm in the priors) and T10 only 13 cm below T1
#    (25 cm), so a rigid fit of those priors would tilt the thorax frame by its error. The priors below are this
#    subject's landmarks in an ISB-like thorax frame (Wu et al. 2005: y from mid(XIPH, T10) to mid(STER, T1), z
#    normal to their plane, to the right; origin 1 cm behind and 5 mm above STER, as study_29 puts MAN), in the
#    rest window, rounded to the mm: the thorax frame is that frame, and the thorax scale comes out near 1.
#    STERr and STERl (2 cm either side of STER) are left out: on the thorax their priors would enter the rigid
#    fit of the thorax frame in calibration; four landmarks suffice.
#  - Clavicle: CLAV_SC and CLAV_AC landmarks (study_29 priors); CLAVm, CLAV_ant, CLAV_post, CLAVl technical,
#    along the SC-AC line, CLAV_ant and CLAV_post either side of it (they carry the clavicle's axial rotation).
#  - Scapula: SCAP_AA (acromial angle: 35 mm behind ACRO_tip and 133 mm from SCAP_RS in the rest window, so here
#    it really is the angle, unlike wu_bioptim's SCAP_AA), SCAP_RS (root of the spine = trigonum spinae), SCAP_IA,
#    SCAP_CP (coracoid), landmarks with the study_29 priors of SCAP_AA, SCAP_TS, SCAP_IA, SCAP_Cor. ACRO_tip,
#    SCAPl, SCAPm (on the spine between AA and RS), SCAP_SA (superior angle, 31 mm above RS) technical.
#  - Humerus: EPICl, EPICm landmarks (study_29 EPI_lat, EPI_med); DELT, ARMl, ARMm, ARMp_up, ARMp_do technical.
#  - Ulna: LARM_elb (olecranon: 48 and 56 mm from the epicondyles) landmark with study_29's ELB prior; STYLu
#    (ulnar styloid) landmark with wu_bioptim's ULNA prior (pro_sup = 0 is the neutral forearm, as in MoBL);
#    LARMm, LARMl, LARM_ant technical.
#  - Radius: STYLr (radial styloid) landmark with wu_bioptim's RADIUS prior; STYLr_up, WRIST technical.
#  - Hand: INDEX and LASTC (second and fifth metacarpal heads, 43 mm apart) landmarks with wu_bioptim's MET2
#    and MET5 priors; MEDH, LATH technical.
# required: the file carries every marker of the set; SCAP_CP (16 % missing, during the reach) and LARMl, STYLu,
# LASTC, MEDH (4-8 %) have gaps, filled or excluded frame by frame as kinematics.ik.max_gap_frames says.
name: pyomeca_box_lift
markers:
  STER:      {segment: thorax,   position: [0.010, -0.005, 0.000],     required: true, landmark: true}
  XIPH:      {segment: thorax,   position: [0.026, -0.174, 0.000],     required: true, landmark: true}
  T1:        {segment: thorax,   position: [-0.161, 0.016, 0.000],     required: true, landmark: true}
  T10:       {segment: thorax,   position: [-0.176, -0.116, 0.000],    required: true, landmark: true}
  CLAV_SC:   {segment: clavicle, position: [0.012, 0.010, 0.008],      required: true, landmark: true}
  CLAVm:     {segment: clavicle, position: [0.008, 0.016, 0.037],      required: true, landmark: false}
  CLAV_ant:  {segment: clavicle, position: [0.012, 0.015, 0.062],      required: true, landmark: false}
  CLAV_post: {segment: clavicle, position: [-0.015, 0.030, 0.070],     required: true, landmark: false}
  CLAVl:     {segment: clavicle, position: [-0.001, 0.029, 0.095],     required: true, landmark: false}
  CLAV_AC:   {segment: clavicle, position: [-0.005, 0.035, 0.125],     required: true, landmark: true}
  ACRO_tip:  {segment: scapula,  position: [0.010, 0.000, 0.030],      required: true, landmark: false}
  SCAP_AA:   {segment: scapula,  position: [-0.035, 0.005, 0.020],     required: true, landmark: true}
  SCAPl:     {segment: scapula,  position: [-0.046, 0.001, -0.013],    required: true, landmark: false}
  SCAPm:     {segment: scapula,  position: [-0.056, -0.004, -0.046],   required: true, landmark: false}
  SCAP_RS:   {segment: scapula,  position: [-0.070, -0.010, -0.090],   required: true, landmark: true}
  SCAP_SA:   {segment: scapula,  position: [-0.060, 0.020, -0.085],    required: true, landmark: false}
  SCAP_IA:   {segment: scapula,  position: [-0.075, -0.125, -0.075],   required: true, landmark: true}
  SCAP_CP:   {segment: scapula,  position: [0.025, -0.030, -0.030],    required: true, landmark: true}
  DELT:      {segment: humerus,  position: [0.010, -0.120, 0.030],     required: true, landmark: false}
  ARMl:      {segment: humerus,  position: [-0.010, -0.150, 0.045],    required: true, landmark: false}
  ARMm:      {segment: humerus,  position: [0.010, -0.190, -0.045],    required: true, landmark: false}
  ARMp_up:   {segment: humerus,  position: [-0.045, -0.170, 0.010],    required: true, landmark: false}
  ARMp_do:   {segment: humerus,  position: [-0.045, -0.220, 0.000],    required: true, landmark: false}
  EPICl:     {segment: humerus,  position: [0.0078, -0.2891, 0.0226],  required: true, landmark: true}
  EPICm:     {segment: humerus,  position: [0.0041, -0.2919, -0.0522], required: true, landmark: true}
  LARM_elb:  {segment: ulna,     position: [-0.025, 0.005, 0.000],     required: true, landmark: true}
  LARMm:     {segment: ulna,     position: [-0.010, -0.060, -0.010],   required: true, landmark: false}
  LARMl:     {segment: ulna,     position: [0.020, -0.070, 0.050],     required: true, landmark: false}
  LARM_ant:  {segment: ulna,     position: [0.040, -0.110, 0.020],     required: true, landmark: false}
  STYLu:     {segment: ulna,     position: [0.0090, -0.2383, 0.0659],  required: true, landmark: true}
  STYLr:     {segment: radius,   position: [0.0625, -0.2392, 0.0183],  required: true, landmark: true}
  STYLr_up:  {segment: radius,   position: [0.055, -0.210, 0.025],     required: true, landmark: false}
  WRIST:     {segment: radius,   position: [0.042, -0.239, 0.050],     required: true, landmark: false}
  INDEX:     {segment: hand,     position: [0.0167, -0.0714, 0.0299],  required: true, landmark: true}
  LASTC:     {segment: hand,     position: [-0.0298, -0.0494, 0.0165], required: true, landmark: true}
  MEDH:      {segment: hand,     position: [-0.020, -0.030, 0.020],    required: true, landmark: false}
  LATH:      {segment: hand,     position: [0.012, -0.035, 0.025],     required: true, landmark: false}

# Recorded but not used: the pelvis (the model's ground is the thorax), STERr and STERl (see the thorax note),
# and the eight markers of the box ("boite:" subject).
ignored: [ASISr, ASISl, PSISr, PSISl, STERr, STERl, gauche_ext, gauche_int, droite_int, droite_ext, avant_gauche,
          avant_droit, arriere_droit, arriere_gauche]
