"""Lazy attributes of a package (PEP 562): its submodules and the names it re-exports are
imported on first access.

``import resetlab`` then costs only what is used, and a light submodule (the notebook runner,
the comparison command line) starts without loading python-control and scipy.signal, which
take about 2.5 s to import. A name the package re-exports may be the name of a submodule too
(``resetlab.hosidf``, the function, from the module ``resetlab.hosidf``): the package keeps
the function, as an eager ``from .hosidf import hosidf`` would, even after the submodule is
imported (the import system binds each imported submodule on its package).

Written by hand: scientific-python's ``lazy_loader`` does this, but the core depends on
numpy, scipy, numba, matplotlib and python-control only, and this is a few lines.
"""

from __future__ import annotations

import importlib
import sys
import types
from collections.abc import Callable, Mapping, Sequence

__all__ = ["attach"]


def attach(package: str, submodules: Sequence[str], exports: Mapping[str, Sequence[str]]
           ) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """Make the package ``package`` load its ``submodules`` and ``exports`` on first access.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    submodules : sequence of str
        Submodules reachable as attributes (``resetlab.margins``), listed in ``__all__``.
    exports : mapping
        ``submodule -> names`` it re-exports (``"margins": ("loop_margins", ...)``).

    Returns
    -------
    tuple
        The package's ``__getattr__``, its ``__dir__`` and its ``__all__`` (the submodules,
        then the names in the order given).
    """
    module = sys.modules[package]
    source = {name: sub for sub, names in exports.items() for name in names}
    reachable = tuple(submodules)

    def __getattr__(name: str) -> object:
        if name in source:
            value = getattr(importlib.import_module(f".{source[name]}", package), name)
        elif name in reachable:
            value = importlib.import_module(f".{name}", package)
        else:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        module.__dict__[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted(set(module.__dict__) | set(source) | set(reachable))

    class _Package(types.ModuleType):
        def __setattr__(self, name: str, value: object) -> None:
            if name in source and isinstance(value, types.ModuleType):
                return  # a submodule named as a re-exported name: the name stays the export
            super().__setattr__(name, value)

    module.__class__ = _Package
    return __getattr__, __dir__, [*submodules, *source]
