# Robot config of the bundled HRP-2-like biped (values and sources: README.md).
name: hrp2like
urdf: hrp2like.urdf            # relative to this file
root_link: WAIST_LINK
legs:
  right: {joints: [RLEG_HIP_Y, RLEG_HIP_R, RLEG_HIP_P, RLEG_KNEE, RLEG_ANKLE_P, RLEG_ANKLE_R], sole_frame: r_sole}
  left:  {joints: [LLEG_HIP_Y, LLEG_HIP_R, LLEG_HIP_P, LLEG_KNEE, LLEG_ANKLE_P, LLEG_ANKLE_R], sole_frame: l_sole}
locked_joints: {}              # joint: value [rad] for non-leg joints (the model has none)
# Sole outline in the sole frame, counter-clockwise [m]: 0.217 x 0.138, ankle 0.140 from the toe
# edge and 0.077 from the heel edge, centred laterally.
sole_polygon: [[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]]
half_sitting_deg: {RLEG_HIP_Y: 0, RLEG_HIP_R: 0, RLEG_HIP_P: -26, RLEG_KNEE: 50, RLEG_ANKLE_P: -24, RLEG_ANKLE_R: 0,
                   LLEG_HIP_Y: 0, LLEG_HIP_R: 0, LLEG_HIP_P: -26, LLEG_KNEE: 50, LLEG_ANKLE_P: -24, LLEG_ANKLE_R: 0}
# Three spheres per shank (LINK3 frame: origin on the knee axis, shank along -z) and two per foot
# (LINK5 frame: origin at the ankle, sole 0.105 m below) on the sole's centre line, 0.06 m above it.
# The foot spheres are the ones the robot facts fix (shared/spec/hrp2like-model.md): seen from
# above they reach 28 mm behind the heel and 15 mm ahead of the toe; `beyond_sole` gives the
# reason, and `legmotion robot check` reports them as a documented warning, not a failure.
collision_spheres:             # center in the link frame [m]
  - {name: r_shank_0, link: RLEG_LINK3, center: [0.0, 0.0, -0.05], radius: 0.055}
  - {name: r_shank_1, link: RLEG_LINK3, center: [0.0, 0.0, -0.15], radius: 0.055}
  - {name: r_shank_2, link: RLEG_LINK3, center: [0.0, 0.0, -0.25], radius: 0.055}
  - {name: r_foot_heel, link: RLEG_LINK5, center: [-0.04, 0.0, -0.045], radius: 0.065,
     beyond_sole: &fixed_by_spec "fixed by the robot facts (shared/spec/hrp2like-model.md: radius 0.065 m, 0.04 m behind and 0.09 m ahead of the ankle, 0.06 m above the sole), chosen so that the nominal stance keeps 0.06 m between the feet and soles side by side the 0.03 m foot margin apart keep more than d_s; soles one behind the other need 0.073 m between heel and toe"}
  - {name: r_foot_toe, link: RLEG_LINK5, center: [0.09, 0.0, -0.045], radius: 0.065,
     beyond_sole: *fixed_by_spec}
  - {name: l_shank_0, link: LLEG_LINK3, center: [0.0, 0.0, -0.05], radius: 0.055}
  - {name: l_shank_1, link: LLEG_LINK3, center: [0.0, 0.0, -0.15], radius: 0.055}
  - {name: l_shank_2, link: LLEG_LINK3, center: [0.0, 0.0, -0.25], radius: 0.055}
  - {name: l_foot_heel, link: LLEG_LINK5, center: [-0.04, 0.0, -0.045], radius: 0.065,
     beyond_sole: *fixed_by_spec}
  - {name: l_foot_toe, link: LLEG_LINK5, center: [0.09, 0.0, -0.045], radius: 0.065,
     beyond_sole: *fixed_by_spec}
collision_pairs: left_vs_right   # every left sphere against every right sphere (25 pairs)
