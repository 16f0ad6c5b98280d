description: arms straight out to the sides at shoulder height, palms down (twist shared by shoulder and forearm)
angles:
  left_shoulder.pivot: 90
  right_shoulder.pivot: 90
  left_shoulder.twist: 45
  right_shoulder.twist: 45
  left_elbow.twist: 45
  right_elbow.twist: 45
ground: true
