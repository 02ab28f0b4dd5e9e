# Upper-limb skeleton of exomuscle: seven bodies, twelve independent coordinates.
#
# Bone frames, joint centres and the elbow and pronation-supination axes are those of the Holzbaur-derived
# MoBL-ARMS model (Saul et al. 2015, derived from Holzbaur et al. 2005; file MoBL_ARMS_module6_7_CMC.osim,
# sha256 recorded in provenance below), read off its <location_in_parent> and <TransformAxis> elements, so that
# the via points of the study's Appendix C (given in those bone frames) can be placed unchanged.
# Units: metres, radians. Frames: x anterior, y superior, z lateral (right arm), as in OpenSim.
#
# What differs from MoBL and why:
#  - The thorax is fixed to ground. Recordings are re-expressed in the thorax frame (a rigid fit of the thorax
#    markers per frame) before identification, and gravity is rotated into it; the thorax's own accelerations
#    are neglected (seated, slow tasks; the thorax excursion is reported per trial).
#  - The thorax frame origin is the incisura jugularis (IJ); MoBL's thorax origin lies within a few mm of it.
#  - MoBL's phantom "unrot" bodies and coordinate couplers are dropped: the chain is serial
#    thorax -> clavicle -> scapula -> humerus -> ulna -> radius -> hand, so glenohumeral angles are relative to
#    the scapula.
#  - The glenohumeral joint uses a flexion (z) / abduction (-x) / axial rotation (y) sequence instead of MoBL's
#    Y-X-Y globe angles, whose gimbal lock at zero elevation (the arm at the side, the whole of E.FE) makes
#    identification ill-posed.
#  - The wrist is two rotations at MoBL's radiocarpal centre: flexion about x, then ulnar deviation about -z of the
#    radius frame. pro_sup = 0 is the neutral forearm (thumb forward, palm facing the body), as in MoBL, so the
#    palm faces -z and flexion turns the hand about the anterior axis. MoBL's proximal-row splines are not
#    reproduced (no muscle of the study crosses the wrist).
provenance:
  source: MoBL_ARMS_module6_7_CMC.osim (Holzbaur-derived MoBL-ARMS, OpenSim 3 format)
  sha256: 93f499195ada9807a1dbe2dfcee409bab9b299004fe6beca565ea4fc4656a7c2
  reference_height_m: 1.75   # 50th-percentile adult male represented by the Holzbaur model
  reference_mass_kg: 75.0

bodies: [thorax, clavicle, scapula, humerus, ulna, radius, hand]

joints:
  - name: sternoclavicular
    parent: thorax
    child: clavicle
    location: [0.006325, 0.00693, 0.025465]
    coordinates:
      - {name: sc_protraction, axis: [0.0153, 0.9892987, -0.14509996], range_deg: [-50, 30], neutral_deg: -7.26}
      - {name: sc_elevation,   axis: [-0.99447254, 0.0, -0.10499695], range_deg: [-20, 50], neutral_deg: 3.07}
  - name: acromioclavicular
    parent: clavicle
    child: scapula
    location: [-0.01433, 0.02007, 0.135535]
    coordinates:
      - {name: ac_protraction,       axis: [0.15709493, 0.94726859, -0.27929088], range_deg: [-40, 40], neutral_deg: -1.47}
      - {name: ac_upward_rotation,   axis: [-0.75408404, 0.29759402, 0.58548703], range_deg: [-30, 60], neutral_deg: 11.88}
      - {name: ac_tilt,              axis: [0.63769985, 0.11859997, 0.76109982], range_deg: [-40, 40], neutral_deg: 5.34}
  - name: glenohumeral
    parent: scapula
    child: humerus
    location: [-0.00955, -0.034, 0.009]
    coordinates:
      - {name: shoulder_flexion,   axis: [0.0, 0.0, 1.0],  range_deg: [-60, 180], neutral_deg: 0.0}
      - {name: shoulder_abduction, axis: [-1.0, 0.0, 0.0], range_deg: [-60, 85], neutral_deg: 0.0}
      - {name: shoulder_rotation,  axis: [0.0, 1.0, 0.0],  range_deg: [-90, 100], neutral_deg: 0.0}
  - name: elbow
    parent: humerus
    child: ulna
    location: [0.0061, -0.2904, -0.0123]
    coordinates:
      - {name: elbow_flexion, axis: [0.04940001, 0.03660001, 0.99810825], range_deg: [-5, 150], neutral_deg: 0.0}
  - name: radioulnar
    parent: ulna
    child: radius
    location: [0.0004, -0.011503, 0.019999]
    coordinates:
      - {name: pro_sup, axis: [-0.01716099, 0.99266564, -0.11966796], range_deg: [-90, 90], neutral_deg: 0.0}
  - name: radiocarpal
    parent: radius
    child: hand
    location: [0.018, -0.242, 0.025]
    coordinates:
      - {name: wrist_flexion,   axis: [1.0, 0.0, 0.0],  range_deg: [-70, 80], neutral_deg: 0.0}
      - {name: wrist_deviation, axis: [0.0, 0.0, -1.0], range_deg: [-25, 40], neutral_deg: 0.0}

# Segment endpoints used for scaling and for the anthropometric table (de Leva 1996 endpoints):
# each length is the distance between two points given in the named frames.
segments:
  humerus: {proximal: [humerus, [0.0, 0.0, 0.0]], distal: [humerus, [0.0061, -0.2904, -0.0123]], de_leva: upper_arm}
  forearm: {proximal: [ulna, [0.0, 0.0, 0.0]], distal: [radius, [0.018, -0.242, 0.025]], de_leva: forearm}
  hand:    {proximal: [hand, [0.0, 0.0, 0.0]], distal: [hand, [0.0, -0.080, 0.0]], de_leva: hand}

# Bodies without a de Leva segment keep the reference model's mass properties, scaled by body mass and
# segment scale (mass ~ body mass, inertia ~ mass * scale^2). Inertia: [xx, yy, zz, xy, xz, yz] about the COM.
reference_inertia:
  clavicle: {mass: 0.156, com: [-0.011096, 0.0063723, 0.054168], inertia: [0.00024259, 0.00025526, 0.00004442, -0.00001898, -0.00006994, 0.00005371]}
  scapula:  {mass: 0.70396, com: [-0.054694, -0.035032, -0.043734], inertia: [0.0012429, 0.0011504, 0.0013651, 0.0004494, 0.00040922, 0.0002411]}
# Share of the de Leva forearm that rides on the ulna (rest on the radius), from the reference model's masses
# (ulna 1.1053 kg, radius 0.23359 kg).
forearm_ulna_fraction: 0.8255
