description: relaxed standing - palms toward the thighs, elbows and knees softly bent, head level
angles:
  left_shoulder.twist: 10
  right_shoulder.twist: 10
  left_elbow.flexion: 12
  right_elbow.flexion: 12
  left_elbow.twist: 70
  right_elbow.twist: 70
  left_wrist.flexion: 5
  right_wrist.flexion: 5
  left_thigh.flexion: 4
  right_thigh.flexion: 4
  left_knee.flexion: 6
  right_knee.flexion: 6
  left_ankle.flexion: 2
  right_ankle.flexion: 2
  vertebra_5.flexion: 3
  neck.flexion: -3
ground: true
