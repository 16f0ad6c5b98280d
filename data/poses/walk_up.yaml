description: walk cycle, up - the right foot rises on its toes pushing the body up, the left leg reaches forward
angles:
  right_thigh.flexion: -10
  right_knee.flexion: 2
  right_ankle.flexion: -15
  right_toe.flexion: -20
  left_thigh.flexion: 30
  left_knee.flexion: 25
  left_ankle.flexion: 5
  left_shoulder.flexion: -12
  right_shoulder.flexion: 12
  left_elbow.flexion: 15
  right_elbow.flexion: 25
  left_elbow.twist: 60
  right_elbow.twist: 60
ground: true
