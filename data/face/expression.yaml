# Parke's expression parameters (what the face does now). Each: default, range [min, max], unit,
# the Parke operation that applies it, and its region (brow | eyes | mouth) for layering.
# Operations: procedural (eyes, lids, pupils), interpolation (between a region's two extreme
# shapes), rotation (the jaw), scaling (a region about a centre), offset (position offsets).
# Angles are radians in Python (the CLI takes degrees). Muscle contractions (0..1) are added to
# this table from muscles.yaml by face.rig.
jaw_rotation:          {default: 0.0, min: -0.0087, max: 0.4363, unit: rad, op: rotation, region: mouth, doc: "mouth opening: jaw turn about the hinge axis (-0.5 .. 25 degrees)"}
jaw_forward:           {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: mouth, doc: "jaw thrust forward (+) / back"}
jaw_lateral:           {default: 0.0, min: -1.0, max: 1.0, unit: "x 5 mm", op: offset, region: mouth, doc: "jaw shift to the face's left (+) / right"}
lips_together:         {default: 0.0, min: 0.0, max: 1.0, unit: "1", op: rotation, region: mouth, doc: "lower lip stays with the upper lip while the jaw turns (ARKit mouthClose; p b m)"}
mouth_width:           {default: 0.0, min: -1.0, max: 1.0, unit: "x 25 %", op: scaling, region: mouth, doc: "mouth region scaled sideways about the mouth centre"}
mouth_expression_left: {default: 0.0, min: -1.0, max: 1.0, unit: "1", op: interpolation, region: mouth, doc: "smile (+1) / frown (-1) shape of the left mouth corner"}
mouth_expression_right: {default: 0.0, min: -1.0, max: 1.0, unit: "1", op: interpolation, region: mouth, doc: "smile (+1) / frown (-1) shape of the right mouth corner"}
upper_lip_position:    {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: mouth, doc: "upper lip raised (+) / lowered"}
lower_lip_position:    {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: mouth, doc: "lower lip lowered (+) / raised"}
mouth_corner_left:     {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: mouth, doc: "left mouth corner up (+) / down"}
mouth_corner_right:    {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: mouth, doc: "right mouth corner up (+) / down"}
mouth_lateral:         {default: 0.0, min: -1.0, max: 1.0, unit: "x 6 mm", op: offset, region: mouth, doc: "whole mouth shifted to the face's left (+) / right"}
lip_roll_upper:        {default: 0.0, min: 0.0, max: 1.0, unit: "1", op: offset, region: mouth, doc: "upper lip rolled in"}
lip_roll_lower:        {default: 0.0, min: 0.0, max: 1.0, unit: "1", op: offset, region: mouth, doc: "lower lip rolled in"}
cheek_puff:            {default: 0.0, min: 0.0, max: 1.0, unit: "x 6 mm", op: offset, region: mouth, doc: "cheeks pushed out"}
tongue_out:            {default: 0.0, min: 0.0, max: 1.0, unit: "x 28 mm", op: offset, region: mouth, doc: "tongue pushed forward"}
eyebrow_arch_left:     {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: interpolation, region: brow, doc: "left brow between flat (-1) and arched (+1) shapes"}
eyebrow_arch_right:    {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: interpolation, region: brow, doc: "right brow between flat (-1) and arched (+1) shapes"}
eyebrow_separation:    {default: 0.0, min: -1.0, max: 1.0, unit: "x 4 mm", op: offset, region: brow, doc: "inner brows apart (+) / together"}
eyebrow_height_left:   {default: 0.0, min: -1.0, max: 1.0, unit: "x 6 mm", op: offset, region: brow, doc: "left brow up (+) / down"}
eyebrow_height_right:  {default: 0.0, min: -1.0, max: 1.0, unit: "x 6 mm", op: offset, region: brow, doc: "right brow up (+) / down"}
eyelid_opening_left:   {default: 1.0, min: 0.0, max: 1.5, unit: "1", op: procedural, region: eyes, doc: "upper lid: 0 closed on the lower lid, 1 rest, 1.5 wide"}
eyelid_opening_right:  {default: 1.0, min: 0.0, max: 1.5, unit: "1", op: procedural, region: eyes, doc: "upper lid: 0 closed on the lower lid, 1 rest, 1.5 wide"}
lower_lid_raise_left:  {default: 0.0, min: -0.3, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "lower lid raised toward the closed line"}
lower_lid_raise_right: {default: 0.0, min: -0.3, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "lower lid raised toward the closed line"}
blink_left:            {default: 0.0, min: 0.0, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "blink / wink: combined with the lid opening by max (never stacks)"}
blink_right:           {default: 0.0, min: 0.0, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "blink / wink: combined with the lid opening by max (never stacks)"}
eye_yaw_left:          {default: 0.0, min: -0.6109, max: 0.6109, unit: rad, op: procedural, region: eyes, doc: "gaze to the face's left (+), +-35 degrees"}
eye_yaw_right:         {default: 0.0, min: -0.6109, max: 0.6109, unit: rad, op: procedural, region: eyes, doc: "gaze to the face's left (+), +-35 degrees"}
eye_pitch_left:        {default: 0.0, min: -0.5236, max: 0.4363, unit: rad, op: procedural, region: eyes, doc: "gaze up (+) / down, -30 .. 25 degrees"}
eye_pitch_right:       {default: 0.0, min: -0.5236, max: 0.4363, unit: rad, op: procedural, region: eyes, doc: "gaze up (+) / down, -30 .. 25 degrees"}
pupil_size_left:       {default: 0.35, min: 0.0, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "pupil radius 1 mm (0) .. 4 mm (1)"}
pupil_size_right:      {default: 0.35, min: 0.0, max: 1.0, unit: "1", op: procedural, region: eyes, doc: "pupil radius 1 mm (0) .. 4 mm (1)"}
