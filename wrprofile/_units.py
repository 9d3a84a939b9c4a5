"""Units in names: the old spellings of renamed arguments are refused, naming the new one.

Every quantity with a unit carries the unit in its name (``distance_m``, ``speed_kmh``,
``y_force_n``, ``curve_radius_mm``, ``flange_angle_rad``; ``docs/glossary.md``), in the
Python API as on the command line (``docs/architecture.md`` convention 5).  An argument
renamed for that reason is refused under its old name, so a value in the old unit is never
taken silently in the new one.  :func:`renamed` is the one decorator every renamed
function uses::

    @renamed(curve_radius="curve_radius_mm [mm]")
    def curving_from_table(table, curve_radius_mm, ...): ...

    curving_from_table(t, curve_radius=5e5)
    # RenamedArgumentError: curving_from_table(): the argument 'curve_radius' was renamed;
    # use curve_radius_mm [mm] (the unit is in the name)
"""

from __future__ import annotations

import functools

from wrprofile.errors import RenamedArgumentError

__all__ = ["refuse_renamed", "renamed"]


def refuse_renamed(function: str, given: dict, renames: dict[str, str]) -> None:
    """Raise if ``given`` (the ``**kwargs`` of ``function``) holds an old argument name.

    Parameters
    ----------
    function : str
        Name of the function, for the message.
    given : dict
        Keyword arguments not matched by the signature.
    renames : dict
        Old name -> ``"new_name [unit]"`` (the text shown after "use").

    Raises
    ------
    RenamedArgumentError
        For the first old name (the message names the new one); a plain TypeError-like
        message for any other unexpected keyword.
    """
    for old in given:
        if old in renames:
            raise RenamedArgumentError(
                f"{function}(): the argument {old!r} was renamed; use {renames[old]} (the unit is in the name)")
    if given:
        name = next(iter(given))
        raise RenamedArgumentError(f"{function}() got an unexpected keyword argument {name!r}")


def renamed(**renames: str):
    """Decorator: refuse the old keyword names of a function, naming the new one.

    Parameters
    ----------
    **renames : str
        Old name -> ``"new_name [unit]"`` (the text shown after "use").

    The wrapped function keeps its signature (``inspect.signature``) and docstring; the
    table of renames is its attribute ``renamed_arguments``.  A call without an old name
    costs one set intersection.
    """
    old = frozenset(renames)

    def wrap(func):
        name = func.__qualname__.replace(".<locals>", "")
        if name.endswith(".__init__"):  # a value object: WheelsetState(...)
            name = name[: -len(".__init__")]

        @functools.wraps(func)
        def inner(*args, **kwargs):
            if kwargs and not old.isdisjoint(kwargs):
                refuse_renamed(name, {k: kwargs[k] for k in kwargs if k in old}, renames)
            return func(*args, **kwargs)

        inner.renamed_arguments = dict(renames)
        return inner

    return wrap
