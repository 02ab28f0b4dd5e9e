# Marker set of the default (synthetic) study: 29 skin markers on seven segments, after the protocol the study
# cites (Laitenberger et al.) and named like the Wu-model set of the public recordings where a landmark is shared.
# position: marker location in the unscaled Holzbaur bone frame of its segment (m; x anterior, y superior,
# z lateral); it is scaled with the segment. Radius and hand markers are placed for the forearm in neutral rotation
# (pro_sup = 0, thumb forward, palm facing the body), which is the zero of the Holzbaur model. weight: relative weight in inverse kinematics.
# required: identification stops with an error naming the marker and the file when it is absent.
# landmark: a palpated bony landmark, which defines its bone frame in the static calibration; the others are
# technical (skin) markers, placed anywhere on the segment and located by the calibration.
name: study_29
markers:
  MAN:        {segment: thorax,   position: [0.010, -0.005, 0.000],   required: true, landmark: true}
  XYP:        {segment: thorax,   position: [0.050, -0.170, 0.000],   required: true, landmark: true}
  C7:         {segment: thorax,   position: [-0.120, 0.050, 0.000],   required: true, landmark: true}
  T10:        {segment: thorax,   position: [-0.130, -0.200, 0.000],  required: true, landmark: true}
  CLAV_SC:    {segment: clavicle, position: [0.012, 0.010, 0.008],    required: true, landmark: true}
  CLAV_MID:   {segment: clavicle, position: [0.012, 0.022, 0.070],    required: false, landmark: false}
  CLAV_AC:    {segment: clavicle, position: [-0.005, 0.035, 0.125],   required: true, landmark: true}
  SCAP_AC:    {segment: scapula,  position: [0.000, 0.012, 0.005],    required: true, landmark: true}
  SCAP_AA:    {segment: scapula,  position: [-0.035, 0.005, 0.020],   required: true, landmark: true}
  SCAP_SPINE: {segment: scapula,  position: [-0.050, 0.000, -0.040],  required: false, landmark: false}
  SCAP_TS:    {segment: scapula,  position: [-0.070, -0.010, -0.090], required: true, landmark: true}
  SCAP_IA:    {segment: scapula,  position: [-0.075, -0.125, -0.075], required: true, landmark: true}
  SCAP_Cor:   {segment: scapula,  position: [0.025, -0.030, -0.030],  required: false, landmark: true}
  DELT:       {segment: humerus,  position: [0.010, -0.120, 0.030],   required: true, landmark: false}
  ARM:        {segment: humerus,  position: [-0.020, -0.170, 0.030],  required: true, landmark: false}
  ARM_ANT:    {segment: humerus,  position: [0.035, -0.160, 0.000],   required: false, landmark: false}
  ARM_POST:   {segment: humerus,  position: [-0.035, -0.200, 0.000],  required: false, landmark: false}
  EPI_lat:    {segment: humerus,  position: [0.0078, -0.2891, 0.0226], required: true, landmark: true}
  EPI_med:    {segment: humerus,  position: [0.0041, -0.2919, -0.0522], required: true, landmark: true}
  ELB:        {segment: ulna,     position: [-0.025, 0.005, 0.000],   required: true, landmark: true}
  ULNA_PROX:  {segment: ulna,     position: [-0.020, -0.080, 0.010],  required: false, landmark: false}
  ULNA:       {segment: ulna,     position: [0.005, -0.250, 0.020],   required: true, landmark: true}
  RADIUS:     {segment: radius,   position: [0.0341, -0.2378, 0.0287], required: true, landmark: true}
  RAD_MID:    {segment: radius,   position: [0.0404, -0.1198, 0.0029], required: false, landmark: false}
  RAD_DOR:    {segment: radius,   position: [0.0190, -0.1945, 0.0550], required: false, landmark: false}
  MET2:       {segment: hand,     position: [0.0172, -0.0748, 0.0224],  required: true, landmark: true}
  MET3:       {segment: hand,     position: [-0.0062, -0.0770, 0.0258],  required: false, landmark: true}
  MET5:       {segment: hand,     position: [-0.0315, -0.0601, 0.0184], required: true, landmark: true}
  HAND_DOR:   {segment: hand,     position: [-0.0036, -0.0318, 0.0246],  required: false, landmark: false}
