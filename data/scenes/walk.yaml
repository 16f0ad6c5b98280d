# A walk cycle: one 1.1 s cycle keyed, repeated by `cycle` extrapolation; the pelvis travels
# forward with `cycle_offset` (each repeat adds the cycle's 1.74 m, two steps), so the walk goes on.
# The leg and arm keys are the pose library's walk poses (contact, down, passing, up, then the
# same mirrored) at eighths of the cycle; pelvis.tz keeps the lowest foot on the floor.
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
    keys: [[0.0, 0.0, linear], [1.1, 1.74]]
  # the pelvis height that keeps the lowest point of the body on the floor, sampled 16 times a cycle
  pelvis.tz:
    extrapolation: cycle
    keys: [[0, -0.0611, catmull_rom], [0.06875, -0.0566, catmull_rom], [0.1375, -0.0834, catmull_rom], [0.20625, -0.0264, catmull_rom], [0.275, 0.0046, catmull_rom], [0.34375, 0.024, catmull_rom], [0.4125, 0.0404, catmull_rom], [0.48125, 0.0141, catmull_rom], [0.55, -0.0611, catmull_rom], [0.61875, -0.0566, catmull_rom], [0.6875, -0.0834, catmull_rom], [0.75625, -0.0264, catmull_rom], [0.825, 0.0046, catmull_rom], [0.89375, 0.024, catmull_rom], [0.9625, 0.0404, catmull_rom], [1.03125, 0.0141, catmull_rom], [1.1, -0.0611, catmull_rom]]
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
