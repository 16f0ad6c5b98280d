# Keyframed versus physics: the same keys played back directly (left) and by MuJoCo PD servos
# with inverse-dynamics feed-forward and an assisted root (right), side by side.
name: compare
description: a knee bend and an arm raise, keyframed vs physics-driven (dynamics.mode = compare)
fps: 24
duration: 3.0
size: 480x480

figure: {representation: volume}
face: {enabled: false}
dynamics: {mode: compare, timestep: 0.002}

keys:
  left_shoulder.flexion:  [[0.0, 0], [1.0, 120], [2.0, 120], [3.0, 0]]
  right_shoulder.flexion: [[0.0, 0], [1.0, 120], [2.0, 120], [3.0, 0]]
  left_elbow.flexion:     [[0.0, 5], [1.0, 40], [2.0, 40], [3.0, 5]]
  right_elbow.flexion:    [[0.0, 5], [1.0, 40], [2.0, 40], [3.0, 5]]
  left_thigh.flexion:  [[0.0, 0], [1.5, 24], [3.0, 0]]
  right_thigh.flexion: [[0.0, 0], [1.5, 24], [3.0, 0]]
  left_knee.flexion:   [[0.0, 0], [1.5, 40], [3.0, 0]]
  right_knee.flexion:  [[0.0, 0], [1.5, 40], [3.0, 0]]
  left_ankle.flexion:  [[0.0, 0], [1.5, 16], [3.0, 0]]
  right_ankle.flexion: [[0.0, 0], [1.5, 16], [3.0, 0]]
  # the pelvis goes down and back so the feet stay flat where they are (thigh 24, shank -16
  # degrees, the ankle at 80 % of its range): keyed every 0.25 s, as the drop is not linear in
  # the angles (a key at the bottom alone lets the feet sink 1.3 cm on the way down)
  pelvis.tx: [[0, 0], [0.25, -0.0044], [0.5, -0.0153], [0.75, -0.0292], [1, -0.0425], [1.25, -0.0521], [1.5, -0.0557], [1.75, -0.0521], [2, -0.0425], [2.25, -0.0292], [2.5, -0.0153], [2.75, -0.0044], [3, 0]]
  pelvis.tz: [[0, 0], [0.25, -0.0003], [0.5, -0.0037], [0.75, -0.0136], [1, -0.0297], [1.25, -0.0462], [1.5, -0.0537], [1.75, -0.0462], [2, -0.0297], [2.25, -0.0136], [2.5, -0.0037], [2.75, -0.0003], [3, 0]]
  vertebra_2.flexion:  [[0.0, 0], [1.5, 10], [3.0, 0]]

camera:
  type: fixed
  position: [3.9, -3.1, 1.4]
  target: [0.0, 0.0, 1.0]

aids:
  contacts: true
