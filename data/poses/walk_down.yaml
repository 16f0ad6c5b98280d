description: walk cycle, down - the right leg takes the weight with the knee bent, the body at its lowest
angles:
  right_thigh.flexion: 30
  right_knee.flexion: 50
  right_ankle.flexion: 20
  left_thigh.flexion: -10
  left_knee.flexion: 60
  left_ankle.flexion: -20
  left_toe.flexion: -20
  left_shoulder.flexion: 15
  right_shoulder.flexion: -15
  left_elbow.flexion: 25
  right_elbow.flexion: 15
  left_elbow.twist: 60
  right_elbow.twist: 60
  vertebra_3.flexion: 3
ground: true
