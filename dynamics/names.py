"""The names the ``dynamics`` package accepts, in a module that imports nothing (no MuJoCo, no
numpy), so that the command line and the scene schema can offer them without loading MuJoCo.

:func:`dynamics.simulate.track` checks its ``root`` and ``controller`` against these tuples; the
scene schema (``dynamics.root``, ``dynamics.controller``), ``kinetoscope.physics`` and the CLI's
``--root`` / ``--controller`` take their choices from here.

>>> from dynamics.names import CONTROLLERS, ROOT_MODES
>>> ROOT_MODES, CONTROLLERS
(('free', 'assisted'), ('wbc', 'pd'))

(The scene's ``dynamics.mode`` adds its own ``off`` and ``compare`` to :data:`SIMULATION_MODES`.)
"""

__all__ = ["SIMULATION_MODES", "ROOT_MODES", "CONTROLLERS"]

#: The package's two simulations of a figure: ``passive`` (a ragdoll from a pose,
#: :func:`dynamics.simulate.passive`) and ``track`` (following a reference motion,
#: :func:`dynamics.simulate.track`).
SIMULATION_MODES: tuple[str, ...] = ("passive", "track")

#: How the pelvis is held while tracking: ``free`` (nothing holds it; the figure may fall) or
#: ``assisted`` (a 6-DOF spring-damper root support). The first is the default.
ROOT_MODES: tuple[str, ...] = ("free", "assisted")

#: Who drives the joints while tracking: ``wbc`` (the whole-body QP controller, free root only)
#: or ``pd`` (position servos with an inverse-dynamics feed-forward).
CONTROLLERS: tuple[str, ...] = ("wbc", "pd")
