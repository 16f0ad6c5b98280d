# The demo's pick-up seen close (docs/hands.md): the built-in demo with the camera at the cup.
# kinetoscope render data/scenes/pickup_closeup.yaml --time 4.9 -o grasp.png  (held; 6.4: lifted)
# The figure dips (anticipation), waves with its right hand while it smiles and says "hello",
# blinks, then reaches for the cup on the table with its feet planted, its head looking at the cup,
# closes its fingers around the cup's side and lifts it.
name: pickup_closeup
description: anticipate, wave, smile and say hello, blink, pick up the cup
fps: 24
duration: 6.5
size: 640x480
background: white

figure:
  height: 1.75
  mass: 70
  build: average
  representation: surface   # the skin: one smooth body, no gaps at the joints
  color: "#e0b48c"

face:
  enabled: true
  blinks: true
  seed: 3
  gaze: cup          # the eyes turn to the cup as the head does (face.gaze_weight below)
  speech:
    # "hello", ARPAbet: HH AH L OW
    phonemes:
      - [1.45, 1.55, HH]
      - [1.55, 1.68, AH]
      - [1.68, 1.80, L]
      - [1.80, 2.10, OW]

props:
  - {name: table, type: box, position: [0.58, -0.40, 0.0], size: [0.45, 0.55, 0.80], color: "#a47551", avoid: false}
  - {name: cup, type: cylinder, position: [0.42, -0.30, 0.80], radius: 0.04, height: 0.10, color: "#3f6fb5", avoid: false}

keys:
  # relaxed arms; the left arm keeps hanging as the trunk bows and leans to the cup (swung
  # forward and out against the lean, clear of the thigh)
  left_shoulder.pivot: [[0, 8], [3.2, 8], [3.6, 18], [3.9, 8]]
  left_shoulder.flexion: [[0, 0], [3.0, 0], [3.6, 15], [3.85, 9], [4.3, 13], [5.3, 12.5], [6.2, 7.5]]
  left_elbow.flexion: [[0, 12]]
  # anticipation: a small dip of the whole body before the arm goes up
  left_thigh.flexion:  [[0.4, 0], [0.75, 14], [1.1, 0]]
  right_thigh.flexion: [[0.4, 0], [0.75, 14], [1.1, 0]]
  left_knee.flexion:   [[0.4, 0], [0.75, 28], [1.1, 0]]
  right_knee.flexion:  [[0.4, 0], [0.75, 28], [1.1, 0]]
  left_ankle.flexion:  [[0.4, 0], [0.75, 14], [1.1, 0]]
  right_ankle.flexion: [[0.4, 0], [0.75, 14], [1.1, 0]]
  pelvis.tz:           [[0.4, 0], [0.75, -0.026], [1.1, 0]]
  # the arm: a counter-move down and back (clear of the chest), up, wave, down
  right_shoulder.pivot:
    - [0.0, 8]
    - [0.7, 7]
    - {time: 1.25, value: 85, interpolation: bezier}
    - [3.0, 85]
    - [3.5, 10]
  right_shoulder.flexion: [[0.0, 0], [0.7, -12], [1.25, 0]]
  right_shoulder.twist:  [[0.7, 0], [1.25, -80], [3.0, -80], [3.5, 0]]
  right_elbow.flexion:
    - [0.0, 12]
    - [1.25, 90]
    - [1.55, 60]
    - [1.85, 105]
    - [2.15, 60]
    - [2.45, 105]
    - [2.75, 80]
    - [3.5, 15]
  # the face: neutral, then a smile that stays; an explicit blink besides the automatic ones
  face.au12: [[0.5, 0.0], {time: 1.2, value: 0.8, easing: sine_in_out}]
  face.au6:  [[0.5, 0.0], {time: 1.2, value: 0.5, easing: sine_in_out}]
  face.au45: [[2.55, 0], [2.63, 1], [2.72, 0]]
  face.gaze_weight: [[0, 0], [3.1, 0], {time: 3.6, value: 1, easing: sine_in_out}]

ik:
  - {task: pin, effector: left_foot}
  - {task: pin, effector: right_foot}
  - {task: look_at, target: cup, start: 3.1, blend: 0.6}

# the right hand reaches the cup's side (feet planted, the reach is an IK task), its fingers close
# until each touches the cup, and it lifts the cup 12 cm
hands:
  pose: relaxed
  grasp:
    - {object: cup, hand: right, kind: power, start: 3.4, blend: 1.4}
  carry:
    - {object: cup, hand: right, start: 5.2, end: 6.2, offset: [0.0, 0.0, 0.12]}

# in front of the table, at the cup: the hand, the cup and the table edge fill the frame
camera:
  type: fixed
  position: [1.05, 0.15, 1.10]
  target: [0.40, -0.34, 0.92]
  fov: 30

aids:
  time: true
  ik_targets: false
