description: waving with the right hand - upper arm out to the side, forearm up, palm forward
angles:
  right_clavicle.flexion: 15
  right_shoulder.pivot: 85
  right_shoulder.twist: -85
  right_elbow.flexion: 100
  right_wrist.pivot: 15
  head.pivot: -8
ground: true
