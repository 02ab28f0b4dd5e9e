# Marker set of the public bioptim_exo C3D files (motion/bioptim_exo_wu_adl: subjects Martin and SLT_RD; the
# "membre_sup_kinova" set of the authors' Wu-model bioMod), right arm. Same conventions as study_29.yaml:
# position is the marker in the *unscaled* Holzbaur/MoBL bone frame of its segment (m; x anterior, y superior,
# z lateral). It is only a prior: calibration fits the landmarks' priors to the static trial and then moves every
# marker to where the static trial saw it.
#
# Where the positions come from:
#  - Thorax, clavicle and scapula landmarks shared with study_29 (MAN, XYP, C7, T10, CLAV_SC, CLAV_AC, SCAP_AC,
#    SCAP_IA, SCAP_Cor), the epicondyles, ELB and the humerus markers DELT, ARM: study_29.yaml unchanged.
#  - ULNA, RADIUS, MET2, MET5 (and SEML): the authors' bioMod (wu_converted_definitif_inverse_kinematics.bioMod,
#    whose ulna, radius and hand frames are Holzbaur's), hand positions divided by its 1.17 hand scale. study_29's
#    priors for these four put the styloids side by side mediolaterally at pro_sup = 0, i.e. a supinated
#    forearm, whereas in MoBL's radius frame pro_sup = 0 is the neutral forearm (the BRD insertion on the radial
#    styloid and the pronator quadratus both sit anterior of the ulna, and MoBL's wrist flexion axis runs along
#    x): with study_29's priors every real trial drives pro_sup onto its +90 deg limit (pronation beyond reach);
#    with these, ES spans -40..+58 deg, where the authors' own IK has -34..+58 deg.
#  - SCAP_AA: despite its name (angulus acromialis), in these files it sits on the medial border at the root of
#    the scapular spine: in Martin's static trial it is 122 mm from SCAP_AC and 116 mm from SCAP_IA, and 132 mm
#    from SCAP_AC in the authors' bioMod. It takes study_29's trigonum spinae (SCAP_TS) prior; with the
#    acromial-angle prior its static residual is 71 mm instead of 16 mm and the E.FE marker RMS 16.7 mm
#    instead of 13.1 mm.
#  - SCAP_BACK, SCAP_FRONT (posterior and anterior acromion, meaning inferred from the names; 43 and 46 mm from
#    SCAP_AC in Martin's static trial) and SEML (dorsum of the hand): approximate, and technical markers only
#    (landmark: false), so the prior never drives the fit.
#  - SCAP_Cor: on the scapula (the coracoid is a scapula process), as in study_29; the authors' bioMod attaches
#    it to the clavicle. Its static residual is the largest (48 mm: the prior is generic), but dropping it from
#    the landmarks makes the dynamic residuals and the agreement with the authors' angles worse.
# required: both subjects' files carry every marker except ELB (absent from Martin's files), so ELB is optional;
# the technical SCAP_BACK, SCAP_FRONT and SEML are optional too, so a file without them still identifies.
# Unlabelled trajectories (*21..*29) and the Kinova:* robot markers are not part of the set.
name: wu_bioptim
markers:
  MAN:        {segment: thorax,   position: [0.010, -0.005, 0.000],    required: true,  landmark: true}
  XYP:        {segment: thorax,   position: [0.050, -0.170, 0.000],    required: true,  landmark: true}
  C7:         {segment: thorax,   position: [-0.120, 0.050, 0.000],    required: true,  landmark: true}
  T10:        {segment: thorax,   position: [-0.130, -0.200, 0.000],   required: true,  landmark: true}
  CLAV_SC:    {segment: clavicle, position: [0.012, 0.010, 0.008],     required: true,  landmark: true}
  CLAV_AC:    {segment: clavicle, position: [-0.005, 0.035, 0.125],    required: true,  landmark: true}
  SCAP_AC:    {segment: scapula,  position: [0.000, 0.012, 0.005],     required: true,  landmark: true}
  SCAP_AA:    {segment: scapula,  position: [-0.070, -0.010, -0.090],  required: true,  landmark: true}
  SCAP_IA:    {segment: scapula,  position: [-0.075, -0.125, -0.075],  required: true,  landmark: true}
  SCAP_Cor:   {segment: scapula,  position: [0.025, -0.030, -0.030],   required: true,  landmark: true}
  SCAP_BACK:  {segment: scapula,  position: [-0.040, 0.015, 0.000],    required: false, landmark: false}
  SCAP_FRONT: {segment: scapula,  position: [0.020, 0.010, 0.025],     required: false, landmark: false}
  DELT:       {segment: humerus,  position: [0.010, -0.120, 0.030],    required: true,  landmark: false}
  ARM:        {segment: humerus,  position: [-0.020, -0.170, 0.030],   required: true,  landmark: false}
  EPI_lat:    {segment: humerus,  position: [0.0078, -0.2891, 0.0226], required: true,  landmark: true}
  EPI_med:    {segment: humerus,  position: [0.0041, -0.2919, -0.0522], required: true, landmark: true}
  ELB:        {segment: ulna,     position: [-0.025, 0.005, 0.000],    required: false, landmark: true}
  ULNA:       {segment: ulna,     position: [0.0090, -0.2383, 0.0659], required: true,  landmark: true}
  RADIUS:     {segment: radius,   position: [0.0625, -0.2392, 0.0183], required: true,  landmark: true}
  MET2:       {segment: hand,     position: [0.0167, -0.0714, 0.0299], required: true,  landmark: true}
  MET5:       {segment: hand,     position: [-0.0298, -0.0494, 0.0165], required: true, landmark: true}
  SEML:       {segment: hand,     position: [0.0024, -0.0253, 0.0253], required: false, landmark: false}
