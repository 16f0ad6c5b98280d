description: walk cycle, passing - the right leg straight under the body, the left leg swings past it
angles:
  right_thigh.flexion: 0
  right_knee.flexion: 4
  right_ankle.flexion: 2
  left_thigh.flexion: 20
  left_knee.flexion: 55
  left_ankle.flexion: 5
  left_shoulder.flexion: 0
  right_shoulder.flexion: 0
  left_elbow.flexion: 20
  right_elbow.flexion: 20
  left_elbow.twist: 60
  right_elbow.twist: 60
ground: true
