# Body builds (after SAMMIE's slim / fat / muscled body types). A build changes volumes and the
# distribution of the body mass over the segments, never the joint tree or the segment lengths.
#   mass: factor on each group's Dempster mass fractions (the fractions are renormalised to sum
#         to 1, so the body mass is always the one asked for)
#   density: factor on the tissue densities (lean tissue is denser than fat), which sets volumes
#   width: factor on the half widths of the trunk, head and feet ellipsoids
# Groups: head, thorax, abdomen, pelvis, arm, leg (segments in anthropometry.yaml name theirs).
average:
  mass: {}
  density: 1.0
  width: {}
slim:
  mass: {thorax: 0.95, abdomen: 0.85, pelvis: 0.95, arm: 1.05, leg: 1.08, head: 1.08}
  density: 1.02
  width: {thorax: 0.92, abdomen: 0.85, pelvis: 0.92}
muscled:
  mass: {thorax: 1.12, abdomen: 0.88, pelvis: 0.95, arm: 1.25, leg: 1.05, head: 0.95}
  density: 1.04
  width: {thorax: 1.10, abdomen: 0.95, pelvis: 0.98}
heavy:
  mass: {thorax: 1.05, abdomen: 1.30, pelvis: 1.10, arm: 0.90, leg: 0.92, head: 0.85}
  density: 0.95
  width: {thorax: 1.10, abdomen: 1.25, pelvis: 1.12}
