"""crashrecon — reconstruction of motor-vehicle collisions.

The physics core (``crashrecon.core``: ``collinear``, ``springs``, ``chain``,
``pulse``, ``crush``, ``planar``, ``momentum``, ``runout``, ``rail``) works in
plain SI on numpy arrays; units, case files, plots and reports live at the
edges (``units``, ``case``, ``plots``, ``report``, ``cli``). The stable public
functions, with a table from each paper § to its function, are in
:mod:`crashrecon.api` and re-exported here lazily: ``crashrecon.planar_impact``
imports the planar core on first use, and ``import crashrecon`` imports
neither numpy nor anything else heavy.
"""

from crashrecon.errors import CrashReconError

__all__ = ["CrashReconError", "__version__", "api"]


def _version() -> str:
    # on first use: importlib.metadata takes 20–30 ms to import, a third of what a
    # command may take beyond numpy's import (issue 15), and only --version, --json
    # and reports print the version
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("crashrecon")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0.0.0+unknown"


def __getattr__(name: str):
    """``__version__`` and the names of :mod:`crashrecon.api`, each made on first use."""
    import importlib

    if name == "__version__":
        globals()["__version__"] = value = _version()
        return value
    if name == "api":
        return importlib.import_module("crashrecon.api")
    api = importlib.import_module("crashrecon.api")
    if name in api.__all__:
        return getattr(api, name)
    raise AttributeError(f"module 'crashrecon' has no attribute {name!r}")


def __dir__() -> list[str]:
    from crashrecon.api import __all__ as public

    return sorted({*globals(), "__version__", *public})
