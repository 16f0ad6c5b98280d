# Anthropometry of the human figure as fractions of stature H (lengths) and body mass M (masses).
# Source: Winter, "Biomechanics and Motor Control of Human Movement" (after Drillis & Contini for
# lengths, Dempster for masses, centres of mass and radii of gyration); see
# shared/reference/body.md. Rest pose = the anatomical position: standing, facing +X, arms at the
# sides, palms forward, feet on the floor (z = 0 under the soles). Frame: Z up, +Y to the left.

# Winter's landmark heights (x H), kept for reference and used below.
landmarks:
  eye: 0.936
  chin: 0.870
  shoulder: 0.818
  chest: 0.720
  elbow: 0.630
  wrist: 0.485
  fingertip: 0.377
  hip: 0.530
  buttocks: 0.485
  knee: 0.285
  ankle: 0.039
  head_top: 1.000

lengths:            # segment lengths (x H)
  head: 0.130       # vertex to chin
  neck: 0.052       # chin to shoulder
  shoulder_width: 0.259
  chest_width: 0.174
  upper_arm: 0.186
  forearm: 0.146
  hand: 0.108
  hip_width: 0.191
  trunk: 0.288
  thigh: 0.245
  shank: 0.246
  foot_length: 0.152
  foot_width: 0.055

# Joint centres in the rest pose, world coordinates (x H). Left side only; the right side is the
# mirror image (y -> -y). Chosen to reproduce the landmark heights above: shoulder 0.818, elbow
# 0.818 - 0.186, wrist - 0.146, hip joint 0.530, knee 0.285, ankle 0.039, chin (head joint) 0.870.
# Assumptions (not in Winter): the lumbar/thoracic joints share the pelvis-to-shoulder column in
# equal steps; the hip joint centres sit 0.05 H either side of the midline; the glenohumeral centre
# 0.017 H inside the acromion (0.259 H / 2); the foot's MTP joint at 72% of its length from the heel,
# the heel 0.25 foot lengths behind the ankle.
joint_centres:
  pelvis: [0.0, 0.0, 0.530]
  vertebra_1: [0.0, 0.0, 0.575]
  vertebra_2: [0.0, 0.0, 0.620]
  vertebra_3: [0.0, 0.0, 0.665]
  vertebra_4: [0.0, 0.0, 0.710]
  vertebra_5: [0.0, 0.0, 0.755]
  neck: [0.0, 0.0, 0.818]
  head: [0.0, 0.0, 0.870]
  left_clavicle: [0.025, 0.012, 0.800]
  left_shoulder: [0.0, 0.1125, 0.818]
  left_elbow: [0.0, 0.1125, 0.632]
  left_wrist: [0.0, 0.1125, 0.486]
  left_hip: [0.0, 0.050, 0.575]
  left_thigh: [0.0, 0.050, 0.530]
  left_knee: [0.0, 0.050, 0.285]
  left_ankle: [0.0, 0.050, 0.039]
  left_toe: [0.0714, 0.050, 0.012]

# Sites (named points) in the rest pose, world coordinates (x H), with the joint carrying them.
sites:
  left_hand: {joint: left_wrist, at: [0.0, 0.1125, 0.4536]}       # palm centre, 0.3 hand lengths
  left_fingertip: {joint: left_wrist, at: [0.0, 0.1125, 0.378]}
  left_heel: {joint: left_ankle, at: [-0.038, 0.050, 0.0]}
  left_toe_tip: {joint: left_toe, at: [0.114, 0.050, 0.0]}
  left_sole: {joint: left_ankle, at: [0.0, 0.050, 0.0]}           # under the ankle, on the floor
  left_eye: {joint: head, at: [0.045, 0.018, 0.936]}
  right_hand: {joint: right_wrist, at: [0.0, -0.1125, 0.4536]}
  right_fingertip: {joint: right_wrist, at: [0.0, -0.1125, 0.378]}
  right_heel: {joint: right_ankle, at: [-0.038, -0.050, 0.0]}
  right_toe_tip: {joint: right_toe, at: [0.114, -0.050, 0.0]}
  right_sole: {joint: right_ankle, at: [0.0, -0.050, 0.0]}
  right_eye: {joint: head, at: [0.045, -0.018, 0.936]}
  head_top: {joint: head, at: [0.0, 0.0, 1.000]}
  head_centre: {joint: head, at: [0.012, 0.0, 0.936]}
  face_mount: {joint: head, at: [0.0, 0.0, 0.870]}                 # the face frame (offset 0)
  pelvis_centre: {joint: pelvis, at: [0.0, 0.0, 0.530]}

# Segments: one rigid body per joint. from/to are the segment axis end points in the rest pose
# (world, x H); com is the fraction of the way from `from` to `to` (Dempster, proximal end first;
# 0.5 for slices of the trunk); mass is the fraction of M (Dempster; the trunk's thorax 0.216,
# abdomen 0.139 and pelvis 0.142 are shared out over the slices, the clavicles take 0.005 each
# from the thorax, the half pelvises 0.03 each from the pelvis, the toes 0.003 from the foot, the
# neck 0.012 from head + neck 0.081); gyration is Dempster's radius of gyration about the COM as a
# fraction of the segment length (limbs); density in g/cm^3; width is the ellipsoid's half width
# across Y (x H) for trunk slices, head and feet (the depth follows from volume = mass / density);
# group names the build factor that applies (builds.yaml); sole: true moves an ellipsoid's axis up or
# down so that its underside rests exactly on the floor (z = 0) in the rest pose, whatever H, M and build.
segments:
  pelvis:         {joint: pelvis, from: [0, 0, 0.485], to: [0, 0, 0.575], shape: ellipsoid, half_length: 0.55, mass: 0.082, com: 0.5, density: 1.03, width: 0.0955, group: pelvis}
  lumbar_lower:   {joint: vertebra_1, from: [0, 0, 0.575], to: [0, 0, 0.620], shape: ellipsoid, half_length: 0.9, mass: 0.0695, com: 0.5, density: 1.03, width: 0.080, group: abdomen}
  lumbar_upper:   {joint: vertebra_2, from: [0, 0, 0.620], to: [0, 0, 0.665], shape: ellipsoid, half_length: 0.9, mass: 0.0695, com: 0.5, density: 1.03, width: 0.080, group: abdomen}
  thorax_lower:   {joint: vertebra_3, from: [0, 0, 0.665], to: [0, 0, 0.710], shape: ellipsoid, mass: 0.068667, com: 0.5, density: 1.03, width: 0.085, group: thorax}
  thorax_middle:  {joint: vertebra_4, from: [0, 0, 0.710], to: [0, 0, 0.755], shape: ellipsoid, mass: 0.068667, com: 0.5, density: 1.03, width: 0.087, group: thorax}
  thorax_upper:   {joint: vertebra_5, from: [0, 0, 0.755], to: [0, 0, 0.818], shape: ellipsoid, mass: 0.068666, com: 0.5, density: 1.03, width: 0.087, group: thorax}
  neck:           {joint: neck, from: [0, 0, 0.818], to: [0, 0, 0.870], shape: capsule, mass: 0.012, com: 0.5, density: 1.11, gyration: 0.30, group: head}
  head:           {joint: head, from: [0, 0, 0.870], to: [0, 0, 1.000], shape: ellipsoid, mass: 0.069, com: 0.5, density: 1.11, width: 0.045, group: head}
  left_clavicle:  {joint: left_clavicle, from: [0.025, 0.012, 0.800], to: [0.0, 0.1125, 0.818], shape: capsule, mass: 0.005, com: 0.5, density: 1.05, gyration: 0.30, group: thorax}
  left_upper_arm: {joint: left_shoulder, from: [0, 0.1125, 0.818], to: [0, 0.1125, 0.632], shape: capsule, mass: 0.028, com: 0.436, density: 1.07, gyration: 0.322, group: arm}
  left_forearm:   {joint: left_elbow, from: [0, 0.1125, 0.632], to: [0, 0.1125, 0.486], shape: capsule, mass: 0.016, com: 0.430, density: 1.13, gyration: 0.303, group: arm}
  left_hand:      {joint: left_wrist, from: [0, 0.1125, 0.486], to: [0, 0.1125, 0.378], shape: ellipsoid, mass: 0.006, com: 0.506, density: 1.16, width: 0.024, gyration: 0.297, group: arm}
  left_half_pelvis: {joint: left_hip, from: [0, 0.050, 0.575], to: [0, 0.050, 0.530], shape: sphere, mass: 0.030, com: 0.5, density: 1.03, gyration: 0.30, group: pelvis}
  left_thigh:     {joint: left_thigh, from: [0, 0.050, 0.530], to: [0, 0.050, 0.285], shape: capsule, mass: 0.100, com: 0.433, density: 1.05, gyration: 0.323, group: leg}
  left_shank:     {joint: left_knee, from: [0, 0.050, 0.285], to: [0, 0.050, 0.039], shape: capsule, mass: 0.0465, com: 0.433, density: 1.09, gyration: 0.302, group: leg}
  left_foot:      {joint: left_ankle, from: [-0.038, 0.050, 0.018], to: [0.0714, 0.050, 0.018], shape: ellipsoid, sole: true, mass: 0.0115, com: 0.5, density: 1.10, width: 0.0275, gyration: 0.475, group: leg}
  left_toes:      {joint: left_toe, from: [0.0714, 0.050, 0.008], to: [0.114, 0.050, 0.008], shape: ellipsoid, sole: true, mass: 0.003, com: 0.5, density: 1.10, width: 0.0275, gyration: 0.30, group: leg}
