# The default muscle set, placed from landmarks (Waters 1987's nine pairs, the orbicularis oris and
# oculi sphincters, and the further muscles the FACS action units need).
#
# A point is [landmark, [dx, dy, dz]]: the landmark's position plus an offset in face units
# (fu = distance from the chin to the midpoint of the inner brows, ~0.13 m on the default head),
# in the face frame (+x forward, +y the face's left, +z up). `{side}` is replaced by left / right;
# the right side mirrors dy. Linear: omega_deg = zone half-angle; rs, rf = fall-off start / finish
# as multiples of the muscle's length; k = elasticity in fu (displacement at full contraction).
# region: any | upper | lower (lip muscles move only their own lip). sided: false = one midline muscle.
linear:
  # --- Waters' nine pairs
  zygomatic_major:
    bone: ["mouth_corner_{side}", [-0.25, 0.28, 0.36]]
    insertion: ["mouth_corner_{side}", [0.0, 0.0, 0.0]]
    omega_deg: 30
    rs: 1.0
    rf: 1.3
    k: 0.065
  depressor_anguli_oris:
    bone: ["mouth_corner_{side}", [-0.12, 0.12, -0.30]]
    insertion: ["mouth_corner_{side}", [0.0, 0.0, 0.0]]
    omega_deg: 40
    rs: 1.0
    rf: 1.5
    k: 0.055
  frontalis_inner:
    bone: ["brow_inner_{side}", [-0.10, 0.01, 0.45]]
    insertion: ["brow_inner_{side}", [0.0, 0.0, -0.02]]
    omega_deg: 45
    rs: 1.0
    rf: 1.45
    k: 0.075
  frontalis_major:
    bone: ["brow_middle_{side}", [-0.10, 0.0, 0.45]]
    insertion: ["brow_middle_{side}", [0.0, 0.0, -0.02]]
    omega_deg: 40
    rs: 1.0
    rf: 1.4
    k: 0.06
  frontalis_outer:
    bone: ["brow_outer_{side}", [-0.06, -0.03, 0.42]]
    insertion: ["brow_outer_{side}", [0.0, 0.0, -0.02]]
    omega_deg: 42
    rs: 1.0
    rf: 1.45
    k: 0.07
  secondary_frontalis:
    bone: ["brow_inner_{side}", [-0.10, 0.08, 0.38]]
    insertion: ["brow_inner_{side}", [0.0, 0.08, 0.0]]
    omega_deg: 35
    rs: 1.0
    rf: 1.35
    k: 0.03
  labii_nasi:            # levator labii superioris alaeque nasi
    bone: ["eye_inner_{side}", [0.06, -0.05, -0.05]]
    insertion: [upper_lip_top, [-0.04, 0.10, 0.01]]
    omega_deg: 35
    rs: 1.0
    rf: 1.3
    k: 0.04
    region: upper
  inner_labii_nasi:      # levator labii superioris
    bone: ["eye_inner_{side}", [0.0, 0.07, -0.12]]
    insertion: [upper_lip_top, [-0.05, 0.14, 0.0]]
    omega_deg: 35
    rs: 1.0
    rf: 1.3
    k: 0.045
    region: upper
  corrugator:            # lateral corrugator
    bone: ["brow_inner_{side}", [-0.05, -0.06, -0.06]]
    insertion: ["brow_inner_{side}", [0.0, 0.12, 0.02]]
    omega_deg: 45
    rs: 1.0
    rf: 1.5
    k: 0.045
  # --- further muscles the action units need
  depressor_supercilii:  # with procerus: pulls the inner brow down (AU4, AU9)
    bone: ["brow_inner_{side}", [-0.02, -0.04, -0.16]]
    insertion: ["brow_inner_{side}", [0.0, 0.0, 0.0]]
    omega_deg: 40
    rs: 1.0
    rf: 1.5
    k: 0.04
  depressor_labii_inferioris:  # AU16
    bone: [lower_lip_bottom, [-0.08, 0.10, -0.22]]
    insertion: [lower_lip_bottom, [0.0, 0.08, 0.0]]
    omega_deg: 40
    rs: 1.0
    rf: 1.4
    k: 0.045
    region: lower
  risorius:              # AU20
    bone: ["mouth_corner_{side}", [-0.26, 0.30, -0.02]]
    insertion: ["mouth_corner_{side}", [0.0, 0.0, 0.0]]
    omega_deg: 35
    rs: 1.0
    rf: 1.4
    k: 0.07
  buccinator:            # AU14
    bone: ["mouth_corner_{side}", [-0.24, 0.12, 0.0]]
    insertion: ["mouth_corner_{side}", [0.0, 0.0, 0.0]]
    omega_deg: 35
    rs: 1.0
    rf: 1.4
    k: 0.045
  mentalis:              # AU17: raises the chin skin and the lower lip
    sided: false
    bone: [chin, [-0.04, 0.0, 0.20]]
    insertion: [chin, [0.0, 0.0, 0.02]]
    omega_deg: 50
    rs: 1.0
    rf: 1.6
    k: 0.045
    region: lower
sphincter:
  orbicularis_oris:      # AU18, AU22, AU23, AU24
    sided: false
    centre: [upper_lip, [0.0, 0.0, 0.0]]
    lx: 0.30
    ly: 0.17
    k: 0.45
    protrusion: 0.10
    depth: 0.16
  orbicularis_oculi:     # AU6, AU7
    centre: ["eye_inner_{side}", [-0.02, 0.10, 0.0]]
    lx: 0.26
    ly: 0.20
    k: 0.30
    depth: 0.20
