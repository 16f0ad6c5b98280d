"""The four laws of motion between two keys, and every easing of :mod:`kinematics.easing`.

A law maps the normalised time ``t`` of an in-between (0 at the first key, 1 at the second) to
the fraction ``u`` of the way from the first key drawing to the second:

=========================  =======================  =============================================
law                        ``u(t)``                 speed ``du/dt``
=========================  =======================  =============================================
``constant``               ``t``                    constant
``accelerate``             ``1 - cos(pi t / 2)``    0 at the first key, rising
``decelerate``             ``sin(pi t / 2)``        falling to 0 at the second key
``accelerate-decelerate``  ``(1 - cos(pi t)) / 2``  0 at both keys, largest half way
=========================  =======================  =============================================

Aliases: ``linear`` (constant), ``ease-in`` (accelerate), ``ease-out`` (decelerate),
``ease-in-out`` (accelerate-decelerate). Any name of :data:`kinematics.easing.EASINGS`
(``cubic_in_out``, ``sinusoidal``, ...) is a law too.
"""

from __future__ import annotations

import numpy as np

from kinematics.easing import EASINGS, ease
from kinematics.errors import unknown_name

__all__ = ["LAWS", "LAW_ALIASES", "law", "check_law"]

_PI = np.pi

_LAW_FUNCS = {
    "constant": lambda t: t * 1.0,
    "accelerate": lambda t: 1.0 - np.cos(t * (_PI / 2.0)),
    "decelerate": lambda t: np.sin(t * (_PI / 2.0)),
    "accelerate-decelerate": lambda t: 0.5 * (1.0 - np.cos(t * _PI)),
}
#: The four laws of motion.
LAWS: tuple[str, ...] = tuple(_LAW_FUNCS)
#: Other names for them.
LAW_ALIASES: dict[str, str] = {"linear": "constant", "ease-in": "accelerate",
                               "ease-out": "decelerate", "ease-in-out": "accelerate-decelerate"}


def check_law(name: str, where: str = "law") -> str:
    """The canonical name of a law or easing; :class:`UnknownNameError` listing the valid ones."""
    name = LAW_ALIASES.get(name, name)
    if name in _LAW_FUNCS or name in EASINGS:
        return name
    raise unknown_name("law of motion", name, list(LAWS) + list(LAW_ALIASES) + list(EASINGS), where)


def law(name: str, t, **params) -> np.ndarray:
    """Fraction of the way between two keys at normalised times ``t``.

    Parameters
    ----------
    name : str
        A law (:data:`LAWS`), an alias (:data:`LAW_ALIASES`) or an easing name.
    t : array_like, shape (...)
        Normalised time in [0, 1] (clamped).
    **params
        Parameters of an easing (see :data:`kinematics.easing.EASING_PARAMS`).

    Returns
    -------
    ndarray, shape (...)
        ``u(t)``, exactly 0 at ``t = 0`` and exactly 1 at ``t = 1``.
    """
    name = check_law(name)
    t = np.clip(np.asarray(t, dtype=np.float64), 0.0, 1.0)
    if name in _LAW_FUNCS:
        u = _LAW_FUNCS[name](t)
        u = np.where(t <= 0.0, 0.0, np.where(t >= 1.0, 1.0, u))  # the keys, exactly
        return u if u.ndim else u[()]
    return ease(name, t, **params)
