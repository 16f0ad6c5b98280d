"""Motion without forces: rotations, keyframe curves, paths, joint trees, forward kinematics,
clips and inverse kinematics. Depends on numpy and scipy only; knows nothing about humans,
faces, MuJoCo or pyvista."""

from .errors import KinetoscopeError

__all__ = ["KinetoscopeError"]
