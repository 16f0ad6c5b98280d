"""The MuJoCo mode: figure -> MJCF, passive / tracking / inverse dynamics, comparison metrics."""
