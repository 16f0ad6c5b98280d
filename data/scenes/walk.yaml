# A walk cycle: one 1.1 s cycle keyed, repeated by `cycle` extrapolation; the pelvis travels
# forward with `cycle_offset` (each repeat adds the cycle's 1.3 m), so the walk goes on.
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
    keys: [[0.0, 0.0, linear], [1.1, 1.3]]
  pelvis.tz:
    extrapolation: cycle
    keys: [[0.0, -0.02], [0.275, 0.0], [0.55, -0.02], [0.825, 0.0], [1.1, -0.02]]
  pelvis.yaw:
    extrapolation: cycle
    keys: [[0.0, 4], [0.55, -4], [1.1, 4]]
  left_thigh.flexion:
    extrapolation: cycle
    keys: [[0.0, 25], [0.55, -12], [0.8, 10], [1.1, 25]]
  right_thigh.flexion:
    extrapolation: cycle
    keys: [[0.0, -12], [0.25, 10], [0.55, 25], [1.1, -12]]
  left_knee.flexion:
    extrapolation: cycle
    keys: [[0.0, 5], [0.15, 15], [0.4, 5], [0.7, 60], [0.9, 25], [1.1, 5]]
  right_knee.flexion:
    extrapolation: cycle
    keys: [[0.0, 5], [0.15, 60], [0.35, 25], [0.55, 5], [0.7, 15], [0.95, 5], [1.1, 5]]
  left_ankle.flexion:
    extrapolation: cycle
    keys: [[0.0, 0], [0.1, -5], [0.45, 8], [0.6, -15], [0.85, 0], [1.1, 0]]
  right_ankle.flexion:
    extrapolation: cycle
    keys: [[0.0, -15], [0.3, 0], [0.55, 0], [0.65, -5], [1.0, 8], [1.1, -15]]
  # the arms swing against the legs
  left_shoulder.flexion:
    extrapolation: cycle
    keys: [[0.0, -18], [0.55, 18], [1.1, -18]]
  right_shoulder.flexion:
    extrapolation: cycle
    keys: [[0.0, 18], [0.55, -18], [1.1, 18]]
  left_shoulder.pivot: [[0, 6]]
  right_shoulder.pivot: [[0, 6]]
  left_elbow.flexion:
    extrapolation: cycle
    keys: [[0.0, 10], [0.55, 30], [1.1, 10]]
  right_elbow.flexion:
    extrapolation: cycle
    keys: [[0.0, 30], [0.55, 10], [1.1, 30]]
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
