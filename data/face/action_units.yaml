# FACS action units -> muscle contractions and Parke parameter changes, per unit intensity.
# Targets are added to the rest parameters (intensity 1 = E = maximum). `{side}` expands to left /
# right: a bilateral AU drives both sides, "L12" / "R12" only one. Targets without `{side}`
# (jaw, lips) take the larger of the two sides' intensities. region: brow | eyes | mouth (layering).
# default_side: the side a bare number means for an AU that is one-sided by nature (46, wink).
1:  {name: inner brow raiser, region: brow, targets: {"frontalis_inner_{side}": 1.0, "secondary_frontalis_{side}": 0.4}}
2:  {name: outer brow raiser, region: brow, targets: {"frontalis_outer_{side}": 1.0, "frontalis_major_{side}": 0.5, "eyebrow_arch_{side}": 0.3}}
4:  {name: brow lowerer, region: brow, targets: {"corrugator_{side}": 1.0, "depressor_supercilii_{side}": 0.8, "eyebrow_height_{side}": -0.3}}
5:  {name: upper lid raiser, region: eyes, targets: {"eyelid_opening_{side}": 0.45, "lower_lid_raise_{side}": -0.15}}
6:  {name: cheek raiser, region: eyes, targets: {"orbicularis_oculi_{side}": 0.8, "lower_lid_raise_{side}": 0.35, "eyelid_opening_{side}": -0.1}}
7:  {name: lid tightener, region: eyes, targets: {"lower_lid_raise_{side}": 0.55, "eyelid_opening_{side}": -0.25, "orbicularis_oculi_{side}": 0.3}}
9:  {name: nose wrinkler, region: mouth, targets: {"labii_nasi_{side}": 1.0, "depressor_supercilii_{side}": 0.5, "upper_lip_position": 0.3}}
10: {name: upper lip raiser, region: mouth, targets: {"inner_labii_nasi_{side}": 1.0, "labii_nasi_{side}": 0.3, "upper_lip_position": 0.6}}
12: {name: lip corner puller, region: mouth, targets: {"zygomatic_major_{side}": 0.8, "mouth_expression_{side}": 0.9}}
14: {name: dimpler, region: mouth, targets: {"buccinator_{side}": 1.0, "mouth_corner_{side}": 0.15}}
15: {name: lip corner depressor, region: mouth, targets: {"depressor_anguli_oris_{side}": 0.8, "mouth_expression_{side}": -0.7}}
16: {name: lower lip depressor, region: mouth, targets: {"depressor_labii_inferioris_{side}": 1.0, "lower_lip_position": 0.5}}
17: {name: chin raiser, region: mouth, targets: {mentalis: 1.0, lower_lip_position: -0.4}}
18: {name: lip pucker, region: mouth, targets: {orbicularis_oris: 1.0, mouth_width: -0.8}}
20: {name: lip stretcher, region: mouth, targets: {"risorius_{side}": 1.0, mouth_width: 0.3}}
22: {name: lip funneler, region: mouth, targets: {orbicularis_oris: 0.5, lower_lip_position: 0.3, upper_lip_position: 0.3, mouth_width: -0.3}}
23: {name: lip tightener, region: mouth, targets: {orbicularis_oris: 0.7, lip_roll_upper: 0.2, lip_roll_lower: 0.2}}
24: {name: lip pressor, region: mouth, targets: {orbicularis_oris: 0.4, lip_roll_upper: 0.5, lip_roll_lower: 0.5, lips_together: 1.0}}
25: {name: lips part, region: mouth, targets: {lower_lip_position: 0.6, upper_lip_position: 0.2, "depressor_labii_inferioris_{side}": 0.3, jaw_rotation: 0.03}}
26: {name: jaw drop, region: mouth, targets: {jaw_rotation: 0.26, lower_lip_position: 0.2, upper_lip_position: 0.25}}
27: {name: mouth stretch, region: mouth, targets: {jaw_rotation: 0.43, "risorius_{side}": 0.3, mouth_width: -0.2}}
43: {name: eyes closed, region: eyes, targets: {"eyelid_opening_{side}": -1.0, "lower_lid_raise_{side}": 0.2}}
45: {name: blink, region: eyes, targets: {"blink_{side}": 1.0}}
46: {name: wink, region: eyes, default_side: left, targets: {"blink_{side}": 1.0}}
61: {name: eyes turn left, region: eyes, targets: {"eye_yaw_{side}": 0.5}}
62: {name: eyes turn right, region: eyes, targets: {"eye_yaw_{side}": -0.5}}
63: {name: eyes up, region: eyes, targets: {"eye_pitch_{side}": 0.4}}
64: {name: eyes down, region: eyes, targets: {"eye_pitch_{side}": -0.45}}
