# Parke's conformation parameters: who this face is. Each entry: default, range [min, max], and
# what it changes. Scale factors are dimensionless (1 = the default head); offsets are in the
# unit named in `doc`. `_left` / `_right` entries exist where the two sides may differ.
# Left is the face's own left (+Y in the face frame).
head_aspect:        {default: 1.0, min: 0.85, max: 1.15, doc: "cranium height / width ratio (scales the cranium's vertical semi-axis)"}
head_width:         {default: 1.0, min: 0.85, max: 1.15, doc: "cranium width (scales its lateral semi-axis)"}
face_scale:         {default: 1.0, min: 0.85, max: 1.15, doc: "size of the facial features (nose, lips, cheeks, brows) about the face centre"}
neck_width:         {default: 1.0, min: 0.8, max: 1.3, doc: "neck radius scale"}
forehead_scale:     {default: 1.0, min: 0.85, max: 1.2, doc: "forehead height (vertical scale of the region above the brows)"}
forehead_slope:     {default: 0.0, min: -1.0, max: 1.0, doc: "forehead shape: -1 upright, +1 sloping back (interpolation between two extreme shapes)"}
cheekbone_left:     {default: 0.5, min: 0.0, max: 1.0, doc: "cheek-bone prominence, left"}
cheekbone_right:    {default: 0.5, min: 0.0, max: 1.0, doc: "cheek-bone prominence, right"}
cheek_hollow_left:  {default: 0.3, min: 0.0, max: 1.0, doc: "cheek hollow depth under the cheek bone, left"}
cheek_hollow_right: {default: 0.3, min: 0.0, max: 1.0, doc: "cheek hollow depth under the cheek bone, right"}
eye_height_left:    {default: 0.0, min: -1.0, max: 1.0, doc: "eye position offset up/down, left (x 4 mm)"}
eye_height_right:   {default: 0.0, min: -1.0, max: 1.0, doc: "eye position offset up/down, right (x 4 mm)"}
eye_separation:     {default: 1.0, min: 0.85, max: 1.15, doc: "distance between the eye centres (scale of 62 mm)"}
eyeball_size:       {default: 1.0, min: 0.85, max: 1.15, doc: "eyeball radius (scale of 12 mm)"}
iris_size:          {default: 1.0, min: 0.8, max: 1.2, doc: "iris radius (scale of 5.9 mm)"}
eyelid_size:        {default: 1.0, min: 0.8, max: 1.2, doc: "eye opening height (scale of the rest lid margin angles)"}
eyebrow_separation: {default: 1.0, min: 0.8, max: 1.25, doc: "distance between the brows (scale)"}
nose_length:        {default: 1.0, min: 0.8, max: 1.3, doc: "nose length and projection (scale along the bridge)"}
nostril_width:      {default: 1.0, min: 0.8, max: 1.4, doc: "width across the nostril wings (scale)"}
bridge_width:       {default: 1.0, min: 0.7, max: 1.5, doc: "nose bridge width (scale)"}
lip_width:          {default: 1.0, min: 0.8, max: 1.25, doc: "mouth width at rest (scale of 50 mm corner to corner)"}
lip_thickness:      {default: 1.0, min: 0.6, max: 1.5, doc: "lip fullness (scale)"}
jaw_width:          {default: 1.0, min: 0.8, max: 1.25, doc: "mandible width (scale)"}
chin_shape:         {default: 0.0, min: -1.0, max: 1.0, doc: "chin prominence: -1 receding, +1 prominent (x 6 mm)"}
chin_to_mouth:      {default: 1.0, min: 0.8, max: 1.2, doc: "proportion: mouth height above the chin (scale)"}
chin_to_eye:        {default: 1.0, min: 0.9, max: 1.1, doc: "proportion: eye height above the chin (scale)"}
