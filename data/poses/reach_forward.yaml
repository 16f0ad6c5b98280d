description: reaching forward with the right hand at shoulder height - shoulder flexed, clavicle protracted, trunk leaning in
angles:
  right_clavicle.pivot: 15
  right_shoulder.flexion: 90
  right_elbow.twist: 60
  vertebra_1.flexion: 4
  vertebra_2.flexion: 4
  vertebra_3.flexion: 4
  vertebra_4.twist: 4
  vertebra_5.twist: 4
ground: true
