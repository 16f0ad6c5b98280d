description: arms 45 degrees down from horizontal, palms down and in
angles:
  left_shoulder.pivot: 45
  right_shoulder.pivot: 45
  left_shoulder.twist: 30
  right_shoulder.twist: 30
  left_elbow.twist: 45
  right_elbow.twist: 45
ground: true
