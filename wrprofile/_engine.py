"""Which engine runs the contact search: numpy or the numba-compiled kernels.

Pure Python (no numpy), so that the command line can choose before anything numeric is
imported.  Order of precedence: the ``engine=`` argument of
:func:`wrprofile.contact.contact_table`, then :func:`use` (a context, e.g. the CLI's
``--contact-engine``), then the environment variable ``WRPROFILE_CONTACT_ENGINE``, then ``"auto"``
(numba where it is installed, ``pip install wrprofile[fast]``).  ``docs/contact.md``,
"Engines", says what each costs.
"""

from __future__ import annotations

import contextlib
import contextvars
import importlib
import importlib.util
import os

from wrprofile.errors import SetupError

#: The engine names: ``auto`` (numba where installed), ``numpy``, ``numba``.
ENGINES = ("auto", "numpy", "numba")

_CHOSEN: contextvars.ContextVar[str | None] = contextvars.ContextVar("wrprofile_engine", default=None)


def check(name) -> str:
    """The engine name, checked (``SetupError`` naming the choices)."""
    key = str(name).strip().lower()
    if key not in ENGINES:
        raise SetupError(f"unknown contact engine {name!r} (--contact-engine, engine= or "
                         f"WRPROFILE_CONTACT_ENGINE): use one of " + ", ".join(ENGINES))
    return key


def have_numba() -> bool:
    """Whether numba is installed (without importing it)."""
    return importlib.util.find_spec("numba") is not None


_KERNELS_OK: list = []  # [None] once wrprofile._kernels imported, [exception] if it failed


def _kernels_problem():
    """Why the compiled kernels cannot be used (an exception), or None; imports them once."""
    if not _KERNELS_OK:
        try:
            importlib.import_module("wrprofile._kernels")  # numba, and the on-disk cache locator
        except Exception as exc:  # a numba that does not import here (numpy mismatch, no cache dir)
            _KERNELS_OK.append(exc)
        else:
            _KERNELS_OK.append(None)
    return _KERNELS_OK[0]


def chosen():
    """The engine name in force without an explicit argument: the one set by :func:`use`, else
    ``WRPROFILE_CONTACT_ENGINE``, else ``"auto"`` (not resolved: a fleet passes it to its workers)."""
    return check(_CHOSEN.get() or os.environ.get("WRPROFILE_CONTACT_ENGINE") or "auto")


@contextlib.contextmanager
def use(name, default=None):
    """Run the enclosed contact searches with the engine ``name`` (``None``: no change).

    ``default``: the engine when neither ``name``, an enclosing :func:`use` nor
    ``WRPROFILE_CONTACT_ENGINE`` gives one (the CLI's per-command default)."""
    if name is None and default is not None and not (_CHOSEN.get() or os.environ.get("WRPROFILE_CONTACT_ENGINE")):
        name = default
    token = _CHOSEN.set(check(name)) if name is not None else None
    try:
        yield
    finally:
        if token is not None:
            _CHOSEN.reset(token)


def _how_to_choose_numpy(name) -> str:
    """The fix for a refused numba engine, naming what chose it: the environment variable only when
    neither an argument (a fleet passes the engine in force by name) nor :func:`use` did."""
    env = (os.environ.get("WRPROFILE_CONTACT_ENGINE") or "").strip().lower()
    if env == "numba" and _CHOSEN.get() is None and name in (None, "numba"):
        return "set WRPROFILE_CONTACT_ENGINE=auto or numpy (it says numba here), or use --contact-engine numpy"
    return "use --contact-engine numpy"


def resolve(name=None) -> str:
    """``"numpy"`` or ``"numba"``: the engine that runs.

    Parameters
    ----------
    name : {"auto", "numpy", "numba"}, optional
        ``None``: the one set by :func:`use`, else ``WRPROFILE_CONTACT_ENGINE``, else ``"auto"``.

    Raises
    ------
    SetupError
        An unknown name, or ``"numba"`` where numba is not installed.
    """
    key = chosen() if name is None else check(name)
    if key == "numpy":
        return key
    if not have_numba():
        if key == "numba":
            raise SetupError(f"the numba contact engine needs numba: pip install 'wrprofile[fast]' "
                             f"(or {_how_to_choose_numpy(name)})")
        return "numpy"
    problem = _kernels_problem()
    if problem is None:
        return "numba"
    if key == "numba":
        raise SetupError(f"the numba contact engine does not load here ({type(problem).__name__}: {problem}); "
                         f"{_how_to_choose_numpy(name)}, or set NUMBA_CACHE_DIR to a writable folder")
    return "numpy"  # auto: a numba that does not import is as good as none


def pending_compilation() -> tuple[tuple[str, ...], str]:
    """The compiled kernels that numba will compile on their first call in this process (neither
    loaded here nor in its on-disk cache for this source), and the cache folder.

    ``((), "")`` where that cannot be told (no numba, or a numba whose cache internals differ:
    the question is only asked for a notice).
    """
    try:
        from numba.core.registry import CPUDispatcher

        kernels = importlib.import_module("wrprofile._kernels")
        pending, where = [], ""
        for name, obj in vars(kernels).items():
            if name.startswith("_") or not isinstance(obj, CPUDispatcher):
                continue
            where = str(obj._cache._cache_path)
            # an index that does not match the source's stamp loads as {} (numba recompiles then)
            if not obj.overloads and not obj._cache._cache_file._load_index():
                pending.append(name)
        return tuple(pending), where
    except Exception:  # noqa: BLE001 - private numba internals: no notice rather than a failure
        return (), ""

