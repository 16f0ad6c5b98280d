description: seated on a chair at knee height - thighs horizontal, shanks vertical, hands on the thighs
angles:
  left_thigh.flexion: 90
  right_thigh.flexion: 90
  left_knee.flexion: 90
  right_knee.flexion: 90
  vertebra_1.flexion: 3
  vertebra_2.flexion: 3
  vertebra_3.flexion: 3
  left_shoulder.flexion: 25
  right_shoulder.flexion: 25
  left_elbow.flexion: 55
  right_elbow.flexion: 55
  left_elbow.twist: 70
  right_elbow.twist: 70
ground: true
