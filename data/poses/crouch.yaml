description: a deep crouch - hips and knees bent, ankles dorsiflexed, trunk leaning forward, arms forward for balance
angles:
  left_thigh.flexion: 110
  right_thigh.flexion: 110
  left_knee.flexion: 130
  right_knee.flexion: 130
  left_ankle.flexion: 20
  right_ankle.flexion: 20
  vertebra_1.flexion: 10
  vertebra_2.flexion: 10
  vertebra_3.flexion: 10
  vertebra_4.flexion: 8
  vertebra_5.flexion: 6
  neck.flexion: -20
  head.flexion: -10
  left_shoulder.flexion: 60
  right_shoulder.flexion: 60
  left_elbow.flexion: 20
  right_elbow.flexion: 20
ground: true
