# The human joint tree: the joint table of parametric keyframe animation of articulated bodies
# (Magnenat-Thalmann & Thalmann), kept verbatim (numbers 2-24 and their F/T/P sets), with a 6-DOF
# root (the pelvis, number 1) and a neck and head (F T P; not in the table, number null) so the
# face and the gaze can turn.
#
# Frame: Z up, +X forward (the figure faces +X), +Y to the figure's left. Every joint's rest frame
# is aligned with the world axes (rest rotation identity); joint centres live in anthropometry.yaml.
#
# dofs: listed in the order they are applied (intrinsic): pivot, then flexion, then twist.
# axis: the rotation axis in the joint's rest frame, chosen so that the signs are anatomical:
#   positive flexion = anatomical flexion, positive pivot = abduction (lateral bending to the
#   figure's left on the midline), positive twist = internal rotation (turning to the figure's left
#   on the midline). Right-side axes are the left ones mirrored (x, y, z) -> (-x, y, -z), so the
#   same angles on both sides give mirror-image poses (y -> -y).
# Limits are in rom.yaml.

root: pelvis

joints:
  - {name: pelvis, number: 1, parent: null, dofs: [
      {name: tx, kind: translation, axis: [1, 0, 0]},
      {name: ty, kind: translation, axis: [0, 1, 0]},
      {name: tz, kind: translation, axis: [0, 0, 1]},
      {name: yaw, axis: [0, 0, 1]},
      {name: pitch, axis: [0, 1, 0]},
      {name: roll, axis: [1, 0, 0]}]}

  # the spinal column, vertebra 1 lowest
  - {name: vertebra_1, number: 2, parent: pelvis, angles: F T P, dofs: &spine [
      {name: pivot, axis: [-1, 0, 0]}, {name: flexion, axis: [0, 1, 0]}, {name: twist, axis: [0, 0, 1]}]}
  - {name: vertebra_2, number: 3, parent: vertebra_1, angles: F T P, dofs: *spine}
  - {name: vertebra_3, number: 4, parent: vertebra_2, angles: F T P, dofs: *spine}
  - {name: vertebra_4, number: 5, parent: vertebra_3, angles: F T P, dofs: *spine}
  - {name: vertebra_5, number: 6, parent: vertebra_4, angles: F T P, dofs: *spine}
  - {name: neck, number: null, parent: vertebra_5, angles: F T P, dofs: *spine}
  - {name: head, number: null, parent: neck, angles: F T P, dofs: *spine}

  # left arm (number 7-10); clavicle flexion = elevation, pivot = protraction
  - {name: left_clavicle, number: 7, parent: vertebra_5, angles: F P, dofs: [
      {name: pivot, axis: [0, 0, -1]}, {name: flexion, axis: [1, 0, 0]}]}
  - {name: left_shoulder, number: 8, parent: left_clavicle, angles: F T P, dofs: [
      {name: pivot, axis: [1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, -1]}]}
  - {name: left_elbow, number: 9, parent: left_shoulder, angles: F T, dofs: [
      {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, -1]}]}
  - {name: left_wrist, number: 10, parent: left_elbow, angles: F P, dofs: [
      {name: pivot, axis: [1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}]}

  # right arm (number 11-14)
  - {name: right_clavicle, number: 11, parent: vertebra_5, angles: F P, dofs: [
      {name: pivot, axis: [0, 0, 1]}, {name: flexion, axis: [-1, 0, 0]}]}
  - {name: right_shoulder, number: 12, parent: right_clavicle, angles: F T P, dofs: [
      {name: pivot, axis: [-1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, 1]}]}
  - {name: right_elbow, number: 13, parent: right_shoulder, angles: F T, dofs: [
      {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, 1]}]}
  - {name: right_wrist, number: 14, parent: right_elbow, angles: F P, dofs: [
      {name: pivot, axis: [-1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}]}

  # left leg (number 15-19); hip = the half pelvis (pelvic tilt), thigh = the hip ball joint
  - {name: left_hip, number: 15, parent: pelvis, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}
  - {name: left_thigh, number: 16, parent: left_hip, angles: F T P, dofs: [
      {name: pivot, axis: [1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, -1]}]}
  - {name: left_knee, number: 17, parent: left_thigh, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}
  - {name: left_ankle, number: 18, parent: left_knee, angles: F, dofs: [
      {name: flexion, axis: [0, -1, 0]}]}
  - {name: left_toe, number: 19, parent: left_ankle, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}

  # right leg (number 20-24)
  - {name: right_hip, number: 20, parent: pelvis, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}
  - {name: right_thigh, number: 21, parent: right_hip, angles: F T P, dofs: [
      {name: pivot, axis: [-1, 0, 0]}, {name: flexion, axis: [0, -1, 0]}, {name: twist, axis: [0, 0, 1]}]}
  - {name: right_knee, number: 22, parent: right_thigh, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}
  - {name: right_ankle, number: 23, parent: right_knee, angles: F, dofs: [
      {name: flexion, axis: [0, -1, 0]}]}
  - {name: right_toe, number: 24, parent: right_ankle, angles: F, dofs: [
      {name: flexion, axis: [0, 1, 0]}]}

# left/right pairs for mirroring (each side listed once)
mirror:
  left_clavicle: right_clavicle
  left_shoulder: right_shoulder
  left_elbow: right_elbow
  left_wrist: right_wrist
  left_hip: right_hip
  left_thigh: right_thigh
  left_knee: right_knee
  left_ankle: right_ankle
  left_toe: right_toe
