description: the anatomical position (the rest pose) - standing, facing +X, arms at the sides, palms forward
angles: {}
ground: true
