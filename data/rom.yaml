# Range-of-motion limits (degrees from the anatomical position), the LOW end of the normal ranges
# in shared/reference/body.md (Merck Manual normal ROM; US VA ROM plate; AAOS), used as the default
# hard limits. [lower, upper]: flexion + / extension -, pivot abduction + / adduction -, twist
# internal + / external -. Right-side joints use the same numbers (the signs are mirrored by the
# axes, so the same range means the same anatomy).
#
# A `share` spreads a whole-column range over several joints: the lumbar/thoracic column
# (+80/-25 flexion, +-30 lateral bending, +-30 rotation) over vertebra 1-5 (a fifth each), and the
# cervical range over the neck and head joints (half each).
# The pelvis translations have no limits; its rotations are free (+-180).

spine: {joints: [vertebra_1, vertebra_2, vertebra_3, vertebra_4, vertebra_5], share: 0.2,
        flexion: [-25, 80], pivot: [-30, 30], twist: [-30, 30]}
cervical: {joints: [neck, head], share: 0.5,
           flexion: [-45, 45], pivot: [-45, 45], twist: [-60, 60]}
pelvis: {yaw: [-180, 180], pitch: [-180, 180], roll: [-180, 180]}
clavicle: {flexion: [-5, 35], pivot: [-15, 15]}
shoulder: {flexion: [-50, 180], pivot: [-30, 180], twist: [-90, 70]}
elbow: {flexion: [0, 145], twist: [-80, 80]}
wrist: {flexion: [-70, 80], pivot: [-30, 20]}
hip: {flexion: [-10, 10]}
thigh: {flexion: [-15, 120], pivot: [-25, 45], twist: [-45, 40]}
knee: {flexion: [0, 130]}
ankle: {flexion: [-45, 20]}
toe: {flexion: [-70, 30]}
