"""The names of the figure's three representations, owned here and used by every layer above.

``stick`` (segments and joints), ``volume`` (spheres, ellipsoids and capsules per segment) and
``surface`` (one continuous skin, :mod:`figures.skin`). ``skin`` is accepted everywhere as another
name for ``surface`` (the Python export API said ``skin``, scene files and the CLI ``surface``).

>>> from figures.representations import representation
>>> representation("skin"), representation("volume")
('surface', 'volume')
"""

from __future__ import annotations

from kinematics.errors import unknown_name

__all__ = ["REPRESENTATIONS", "REPRESENTATION_ALIASES", "representation"]

#: The canonical names, in order of detail.
REPRESENTATIONS: tuple[str, ...] = ("stick", "volume", "surface")
#: Other accepted names -> the canonical one.
REPRESENTATION_ALIASES: dict[str, str] = {"skin": "surface"}


def representation(name: str, where: str | None = None) -> str:
    """The canonical representation name of ``name`` (an alias is mapped onto its name).

    Raises
    ------
    UnknownNameError
        ``name`` is neither a representation nor an alias (the message lists them).
    """
    if name in REPRESENTATIONS:
        return name
    if isinstance(name, str) and name in REPRESENTATION_ALIASES:
        return REPRESENTATION_ALIASES[name]
    raise unknown_name("representation", name, REPRESENTATIONS + tuple(REPRESENTATION_ALIASES),
                       where=where)
