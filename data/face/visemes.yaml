# The Oculus / Meta 15 visemes (the default set), in order, with the MPEG-4 viseme number each maps
# to (MPEG-4's 14 visemes plus 0 = none / rest), and the Parke parameter changes and contractions
# that shape the mouth (added to the rest values at weight 1).
sil: {mpeg4: 0, mpeg4_name: none, targets: {}}
PP:  {mpeg4: 1, mpeg4_name: "p b m", targets: {lips_together: 1.0, jaw_rotation: 0.02, orbicularis_oris: 0.15, lip_roll_upper: 0.2, lip_roll_lower: 0.2}}
FF:  {mpeg4: 2, mpeg4_name: "f v", targets: {jaw_rotation: 0.030, lower_lip_position: -0.6, lip_roll_lower: 0.6, upper_lip_position: 0.3}}
TH:  {mpeg4: 3, mpeg4_name: "T D", targets: {jaw_rotation: 0.048, tongue_out: 0.35, lower_lip_position: 0.2}}
DD:  {mpeg4: 4, mpeg4_name: "t d", targets: {jaw_rotation: 0.060, lower_lip_position: 0.2, mouth_width: 0.1}}
kk:  {mpeg4: 5, mpeg4_name: "k g", targets: {jaw_rotation: 0.072, mouth_width: 0.1}}
CH:  {mpeg4: 6, mpeg4_name: "tS dZ S", targets: {jaw_rotation: 0.036, orbicularis_oris: 0.5, mouth_width: -0.4, upper_lip_position: 0.4, lower_lip_position: 0.3}}
SS:  {mpeg4: 7, mpeg4_name: "s z", targets: {jaw_rotation: 0.018, mouth_width: 0.3, lower_lip_position: 0.3, upper_lip_position: 0.3}}
nn:  {mpeg4: 8, mpeg4_name: "n l", targets: {jaw_rotation: 0.048, lower_lip_position: 0.1}}
RR:  {mpeg4: 9, mpeg4_name: "r", targets: {jaw_rotation: 0.042, orbicularis_oris: 0.4, mouth_width: -0.35}}
aa:  {mpeg4: 10, mpeg4_name: "A:", targets: {jaw_rotation: 0.180, lower_lip_position: 0.3}}
E:   {mpeg4: 11, mpeg4_name: "e", targets: {jaw_rotation: 0.090, mouth_width: 0.35, upper_lip_position: 0.2, lower_lip_position: 0.3}}
I:   {mpeg4: 12, mpeg4_name: "I", targets: {jaw_rotation: 0.054, mouth_width: 0.45, upper_lip_position: 0.2, lower_lip_position: 0.2}}
O:   {mpeg4: 13, mpeg4_name: "Q", targets: {jaw_rotation: 0.120, orbicularis_oris: 0.7, mouth_width: -0.5}}
U:   {mpeg4: 14, mpeg4_name: "U", targets: {jaw_rotation: 0.048, orbicularis_oris: 0.95, mouth_width: -0.7}}
