"""The articulated human: joint table, anthropometry, poses, stick / volume / skin geometry, reach."""
