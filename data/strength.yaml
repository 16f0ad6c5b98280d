# Human joint strength limits for dynamics.inverse: peak voluntary joint torque per DOF, in N m per
# kg of body mass (multiply by the figure's mass), as [negative direction, positive direction] of
# our DOF signs (positive flexion = anatomical flexion, positive pivot = abduction / lateral bend to
# the figure's left on the midline, positive twist = internal rotation; ankle flexion + =
# dorsiflexion). Healthy adult male, isometric, mid-range joint angle.
#
# Sources (values are ROUNDED REPRESENTATIVE figures, not a single study's table; individuals vary
# by +-30 % and more; women about 0.7x; older adults less):
#   - knee: systematic review / meta-analysis of isometric knee strength, 13,893 participants,
#     adult healthy males, mid-range angle: extension 2.92-3.45, flexion 1.15-1.62 N m/kg
#     (Sarabon et al. 2021, "Reference values of knee strength", PMC8554160).
#   - shoulder, elbow, wrist, hip, ankle: body-mass-normalised isometric strength of 178 healthy
#     subjects (Harbo, Brincks & Andersen 2012, Eur J Appl Physiol 112:267-275), rounded.
#   - trunk, neck, clavicle (shoulder girdle), toe: order-of-magnitude values from the
#     ergonomics literature (trunk extension > flexion > lateral bend > axial rotation;
#     neck about a sixth of the trunk), rounded; treat as indicative only.
# Joints are matched by their name without the left_/right_ prefix; vertebra_1..5 use "vertebra".
source: "Sarabon et al. 2021 (PMC8554160, knee); Harbo, Brincks & Andersen 2012 (Eur J Appl Physiol 112:267, limbs); rounded representative values for trunk/neck/girdle/toe"
units: N m per kg body mass
joints:
  vertebra:  {flexion: [3.5, 2.5], pivot: [2.5, 2.5], twist: [1.0, 1.0]}
  neck:      {flexion: [0.55, 0.35], pivot: [0.4, 0.4], twist: [0.25, 0.25]}
  head:      {flexion: [0.55, 0.35], pivot: [0.4, 0.4], twist: [0.25, 0.25]}
  clavicle:  {flexion: [0.6, 0.9], pivot: [0.8, 0.8]}
  shoulder:  {flexion: [1.0, 0.9], pivot: [1.0, 0.8], twist: [0.45, 0.6]}
  elbow:     {flexion: [0.8, 1.0], twist: [0.1, 0.1]}
  wrist:     {flexion: [0.12, 0.18], pivot: [0.15, 0.15]}
  hip:       {flexion: [3.0, 2.0]}
  thigh:     {flexion: [3.0, 2.0], pivot: [1.8, 1.8], twist: [0.7, 0.7]}
  knee:      {flexion: [3.0, 1.4]}
  ankle:     {flexion: [2.2, 0.6]}
  toe:       {flexion: [0.25, 0.25]}
