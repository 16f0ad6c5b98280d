"""The parametric face: Parke conformation and expression, Waters muscles, FACS action units, speech, eyes."""
