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
  left_thigh.flexion:  [[0.0, 0], [1.5, 20], [3.0, 0]]
  right_thigh.flexion: [[0.0, 0], [1.5, 20], [3.0, 0]]
  left_knee.flexion:   [[0.0, 0], [1.5, 40], [3.0, 0]]
  right_knee.flexion:  [[0.0, 0], [1.5, 40], [3.0, 0]]
  left_ankle.flexion:  [[0.0, 0], [1.5, 20], [3.0, 0]]
  right_ankle.flexion: [[0.0, 0], [1.5, 20], [3.0, 0]]
  # the pelvis goes down so the feet stay flat where they are (thigh 20, shank -20 degrees)
  pelvis.tz: [[0.0, 0], [1.5, -0.0518], [3.0, 0]]
  vertebra_2.flexion:  [[0.0, 0], [1.5, 10], [3.0, 0]]

camera:
  type: fixed
  position: [3.9, -3.1, 1.4]
  target: [0.0, 0.0, 1.0]

aids:
  contacts: true
