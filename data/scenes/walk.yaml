# A walk cycle: one 1.1 s cycle keyed, repeated by `cycle` extrapolation; the pelvis travels
# forward with `cycle_offset` (each repeat adds the cycle's 1.728 m, two steps), so the walk goes on.
# The leg and arm keys are the pose library's walk poses (contact, down, passing, up, then the
# same mirrored) at eighths of the cycle. pelvis.tx and pelvis.tz are keyed 64 times a cycle so
# the planted foot does not slide: tx moves the pelvis by exactly what the stance foot's sole
# moves back relative to it (the keys' leg swing sets the pace, so the pelvis speed varies over
# the step), tz keeps the lowest point of the body (the soles included) 1 mm in the floor. A
# planted sole moves <= 5 mm per contact phase (it slid 9-10 cm before); the walk starts at
# x = -3.3 m and ends at +3.6 m, on the 14 m floor (it walked off its edge before).
name: walk
description: a keyed walk cycle repeated with cycle / cycle_offset extrapolation
fps: 24
duration: 4.4
size: 640x480

figure: {representation: volume}
face: {enabled: true, blinks: true, seed: 1}

keys:
  pelvis.tx:
    extrapolation: cycle_offset
    keys: [[0, -3.3, catmull_rom], [0.01562, -3.2836, catmull_rom], [0.03438, -3.2502, catmull_rom], [0.05, -3.2133, catmull_rom], [0.06875, -3.1623, catmull_rom], [0.08438, -3.1179, catmull_rom], [0.10313, -3.0675, catmull_rom], [0.11875, -3.0315, catmull_rom], [0.1375, -2.9991, catmull_rom], [0.15313, -2.9806, catmull_rom], [0.17188, -2.9643, catmull_rom], [0.1875, -2.9539, catmull_rom], [0.20625, -2.9437, catmull_rom], [0.22188, -2.9358, catmull_rom], [0.24063, -2.9257, catmull_rom], [0.25625, -2.9155, catmull_rom], [0.275, -2.8996, catmull_rom], [0.29063, -2.8846, catmull_rom], [0.30938, -2.8671, catmull_rom], [0.325, -2.8523, catmull_rom], [0.34375, -2.8334, catmull_rom], [0.35938, -2.8159, catmull_rom], [0.37813, -2.7921, catmull_rom], [0.39375, -2.7691, catmull_rom], [0.4125, -2.737, catmull_rom], [0.42813, -2.7047, catmull_rom], [0.44688, -2.6592, catmull_rom], [0.4625, -2.6183, catmull_rom], [0.48125, -2.5687, catmull_rom], [0.49688, -2.5296, catmull_rom], [0.51563, -2.4877, catmull_rom], [0.53125, -2.4586, catmull_rom], [0.55, -2.4362, catmull_rom], [0.56563, -2.4198, catmull_rom], [0.58438, -2.3864, catmull_rom], [0.6, -2.3495, catmull_rom], [0.61875, -2.2984, catmull_rom], [0.63438, -2.254, catmull_rom], [0.65313, -2.2037, catmull_rom], [0.66875, -2.1677, catmull_rom], [0.6875, -2.1353, catmull_rom], [0.70313, -2.1168, catmull_rom], [0.72188, -2.1004, catmull_rom], [0.7375, -2.0901, catmull_rom], [0.75625, -2.0798, catmull_rom], [0.77188, -2.072, catmull_rom], [0.79063, -2.0618, catmull_rom], [0.80625, -2.0516, catmull_rom], [0.825, -2.0357, catmull_rom], [0.84063, -2.0207, catmull_rom], [0.85938, -2.0033, catmull_rom], [0.875, -1.9885, catmull_rom], [0.89375, -1.9696, catmull_rom], [0.90938, -1.9521, catmull_rom], [0.92813, -1.9282, catmull_rom], [0.94375, -1.9052, catmull_rom], [0.9625, -1.8732, catmull_rom], [0.97813, -1.8409, catmull_rom], [0.99688, -1.7954, catmull_rom], [1.0125, -1.7544, catmull_rom], [1.03125, -1.7049, catmull_rom], [1.04688, -1.6657, catmull_rom], [1.06563, -1.6239, catmull_rom], [1.08125, -1.5948, catmull_rom], [1.1, -1.5723, catmull_rom]]
  # the pelvis height that keeps the lowest point of the body on the floor, sampled 16 times a cycle
  pelvis.tz:
    extrapolation: cycle
    keys: [[0, -0.0526, catmull_rom], [0.01562, -0.0477, catmull_rom], [0.03438, -0.0414, catmull_rom], [0.05, -0.0391, catmull_rom], [0.06875, -0.0428, catmull_rom], [0.08438, -0.0517, catmull_rom], [0.10313, -0.0664, catmull_rom], [0.11875, -0.078, catmull_rom], [0.1375, -0.0844, catmull_rom], [0.15313, -0.0761, catmull_rom], [0.17188, -0.0601, catmull_rom], [0.1875, -0.0448, catmull_rom], [0.20625, -0.0274, catmull_rom], [0.22188, -0.0157, catmull_rom], [0.24063, -0.006, catmull_rom], [0.25625, -0.001, catmull_rom], [0.275, 0.0036, catmull_rom], [0.29063, 0.0075, catmull_rom], [0.30938, 0.0126, catmull_rom], [0.325, 0.0171, catmull_rom], [0.34375, 0.023, catmull_rom], [0.35938, 0.0278, catmull_rom], [0.37813, 0.0332, catmull_rom], [0.39375, 0.0368, catmull_rom], [0.4125, 0.0394, catmull_rom], [0.42813, 0.0393, catmull_rom], [0.44688, 0.035, catmull_rom], [0.4625, 0.0273, catmull_rom], [0.48125, 0.0131, catmull_rom], [0.49688, -0.0024, catmull_rom], [0.51563, -0.0238, catmull_rom], [0.53125, -0.0422, catmull_rom], [0.55, -0.0526, catmull_rom], [0.56563, -0.0477, catmull_rom], [0.58438, -0.0414, catmull_rom], [0.6, -0.0391, catmull_rom], [0.61875, -0.0428, catmull_rom], [0.63438, -0.0517, catmull_rom], [0.65313, -0.0664, catmull_rom], [0.66875, -0.078, catmull_rom], [0.6875, -0.0844, catmull_rom], [0.70313, -0.0761, catmull_rom], [0.72188, -0.0601, catmull_rom], [0.7375, -0.0448, catmull_rom], [0.75625, -0.0274, catmull_rom], [0.77188, -0.0157, catmull_rom], [0.79063, -0.006, catmull_rom], [0.80625, -0.001, catmull_rom], [0.825, 0.0036, catmull_rom], [0.84063, 0.0075, catmull_rom], [0.85938, 0.0126, catmull_rom], [0.875, 0.0171, catmull_rom], [0.89375, 0.023, catmull_rom], [0.90938, 0.0278, catmull_rom], [0.92813, 0.0332, catmull_rom], [0.94375, 0.0368, catmull_rom], [0.9625, 0.0394, catmull_rom], [0.97813, 0.0393, catmull_rom], [0.99688, 0.035, catmull_rom], [1.0125, 0.0273, catmull_rom], [1.03125, 0.0131, catmull_rom], [1.04688, -0.0024, catmull_rom], [1.06563, -0.0238, catmull_rom], [1.08125, -0.0422, catmull_rom], [1.1, -0.0526, catmull_rom]]
  vertebra_3.flexion:
    extrapolation: cycle
    keys: [[0, 0, catmull_rom], [0.1375, 3, catmull_rom], [0.275, 0, catmull_rom], [0.4125, 0, catmull_rom], [0.55, 0, catmull_rom], [0.6875, 3, catmull_rom], [0.825, 0, catmull_rom], [0.9625, 0, catmull_rom], [1.1, 0, catmull_rom]]
  left_shoulder.flexion:
    extrapolation: cycle
    keys: [[0, 20, catmull_rom], [0.1375, 15, catmull_rom], [0.275, 0, catmull_rom], [0.4125, -12, catmull_rom], [0.55, -20, catmull_rom], [0.6875, -15, catmull_rom], [0.825, 0, catmull_rom], [0.9625, 12, catmull_rom], [1.1, 20, catmull_rom]]
  left_elbow.flexion:
    extrapolation: cycle
    keys: [[0, 25, catmull_rom], [0.1375, 25, catmull_rom], [0.275, 20, catmull_rom], [0.4125, 15, catmull_rom], [0.55, 10, catmull_rom], [0.6875, 15, catmull_rom], [0.825, 20, catmull_rom], [0.9625, 25, catmull_rom], [1.1, 25, catmull_rom]]
  left_elbow.twist: [[0, 60]]
  right_shoulder.flexion:
    extrapolation: cycle
    keys: [[0, -20, catmull_rom], [0.1375, -15, catmull_rom], [0.275, 0, catmull_rom], [0.4125, 12, catmull_rom], [0.55, 20, catmull_rom], [0.6875, 15, catmull_rom], [0.825, 0, catmull_rom], [0.9625, -12, catmull_rom], [1.1, -20, catmull_rom]]
  right_elbow.flexion:
    extrapolation: cycle
    keys: [[0, 10, catmull_rom], [0.1375, 15, catmull_rom], [0.275, 20, catmull_rom], [0.4125, 25, catmull_rom], [0.55, 25, catmull_rom], [0.6875, 25, catmull_rom], [0.825, 20, catmull_rom], [0.9625, 15, catmull_rom], [1.1, 10, catmull_rom]]
  right_elbow.twist: [[0, 60]]
  left_thigh.flexion:
    extrapolation: cycle
    keys: [[0, -15, catmull_rom], [0.1375, -10, catmull_rom], [0.275, 20, catmull_rom], [0.4125, 30, catmull_rom], [0.55, 25, catmull_rom], [0.6875, 30, catmull_rom], [0.825, 0, catmull_rom], [0.9625, -10, catmull_rom], [1.1, -15, catmull_rom]]
  left_knee.flexion:
    extrapolation: cycle
    keys: [[0, 35, catmull_rom], [0.1375, 60, catmull_rom], [0.275, 55, catmull_rom], [0.4125, 25, catmull_rom], [0.55, 3, catmull_rom], [0.6875, 50, catmull_rom], [0.825, 4, catmull_rom], [0.9625, 2, catmull_rom], [1.1, 35, catmull_rom]]
  left_ankle.flexion:
    extrapolation: cycle
    keys: [[0, -10, catmull_rom], [0.1375, -20, catmull_rom], [0.275, 5, catmull_rom], [0.4125, 5, catmull_rom], [0.55, 0, catmull_rom], [0.6875, 20, catmull_rom], [0.825, 2, catmull_rom], [0.9625, -15, catmull_rom], [1.1, -10, catmull_rom]]
  left_toe.flexion:
    extrapolation: cycle
    keys: [[0, -30, catmull_rom], [0.1375, -20, catmull_rom], [0.275, 0, catmull_rom], [0.4125, 0, catmull_rom], [0.55, 0, catmull_rom], [0.6875, 0, catmull_rom], [0.825, 0, catmull_rom], [0.9625, -20, catmull_rom], [1.1, -30, catmull_rom]]
  right_thigh.flexion:
    extrapolation: cycle
    keys: [[0, 25, catmull_rom], [0.1375, 30, catmull_rom], [0.275, 0, catmull_rom], [0.4125, -10, catmull_rom], [0.55, -15, catmull_rom], [0.6875, -10, catmull_rom], [0.825, 20, catmull_rom], [0.9625, 30, catmull_rom], [1.1, 25, catmull_rom]]
  right_knee.flexion:
    extrapolation: cycle
    keys: [[0, 3, catmull_rom], [0.1375, 50, catmull_rom], [0.275, 4, catmull_rom], [0.4125, 2, catmull_rom], [0.55, 35, catmull_rom], [0.6875, 60, catmull_rom], [0.825, 55, catmull_rom], [0.9625, 25, catmull_rom], [1.1, 3, catmull_rom]]
  right_ankle.flexion:
    extrapolation: cycle
    keys: [[0, 0, catmull_rom], [0.1375, 20, catmull_rom], [0.275, 2, catmull_rom], [0.4125, -15, catmull_rom], [0.55, -10, catmull_rom], [0.6875, -20, catmull_rom], [0.825, 5, catmull_rom], [0.9625, 5, catmull_rom], [1.1, 0, catmull_rom]]
  right_toe.flexion:
    extrapolation: cycle
    keys: [[0, 0, catmull_rom], [0.1375, 0, catmull_rom], [0.275, 0, catmull_rom], [0.4125, -20, catmull_rom], [0.55, -30, catmull_rom], [0.6875, -20, catmull_rom], [0.825, 0, catmull_rom], [0.9625, 0, catmull_rom], [1.1, 0, catmull_rom]]
  face.au12: [[0, 0.3]]

floor: {size: 14}

camera:
  type: follow
  joint: pelvis
  offset: [1.2, -4.6, 0.5]
  stiffness: 40
  damping: 1.0
  fov: 32

aids:
  trails: [left_toe_tip, right_toe_tip]
  pcurves: [right_hand]
  pcurve_step: 0.1
  contacts: true
