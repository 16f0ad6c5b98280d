description: walk cycle, contact - right heel strikes ahead, left foot pushes off behind, arms swing opposite
angles:
  right_thigh.flexion: 25
  right_knee.flexion: 3
  right_ankle.flexion: 0
  left_thigh.flexion: -15
  left_knee.flexion: 35
  left_ankle.flexion: -10
  left_toe.flexion: -30
  left_shoulder.flexion: 20
  right_shoulder.flexion: -20
  left_elbow.flexion: 25
  right_elbow.flexion: 10
  left_elbow.twist: 60
  right_elbow.twist: 60
ground: true
