"""The optional dependencies (the extras of ``pip install 'resetlab[...]'``), imported on use.

The core needs numpy, scipy, python-control, matplotlib and numba only. What needs more
imports it where it is needed, through :func:`require`, so that without it the call (not
``import resetlab``) fails, with one line naming the call and the extra to install:
``dask`` for :mod:`resetlab.sweep` on a Dask cluster, ``paper`` for the reproduction
suite's notebook runner and report. This module imports nothing heavy: the suite's
commands use it before python-control is loaded.
"""

from __future__ import annotations

import importlib
import types

__all__ = ["MissingExtraError", "require"]


class MissingExtraError(ImportError):
    """An optional dependency is not installed: the message names the extra that installs it.

    A subclass of ``ImportError`` (what a missing module raises), so that code guarding an
    import catches it as usual; the suite's commands answer it in one line.
    """


def require(module: str, extra: str, what: str, *,
            otherwise: str | None = None) -> types.ModuleType:
    """Import ``module``, or raise an ImportError of one line naming the extra to install.

    Parameters
    ----------
    module : str
        The module to import (``"distributed"``, ``"latex2mathml.converter"``).
    extra : str
        The extra of ``resetlab`` that installs it (``"dask"``, ``"paper"``).
    what : str
        The call that needs it and why, the start of the message:
        ``"resetlab.sweep.sweep(workers=2) runs on a Dask cluster"``.
    otherwise : str, optional
        What to do instead, appended as ``"; or <otherwise>"`` (``"give workers=1 to run in
        this process without Dask"``).

    Returns
    -------
    types.ModuleType
        The module.

    Raises
    ------
    MissingExtraError
        If importing ``module`` raises an ``ImportError``, which is chained (it names the
        module found missing, also the error's ``name``): ``"<what>, which needs the <extra>
        extra: pip install 'resetlab[<extra>]'"``, then ``otherwise``, on one line.

    Examples
    --------
    >>> from resetlab._extras import require
    >>> require("json", "paper", "reading a file").__name__
    'json'
    >>> try:
    ...     require("no_such_module", "paper", "run_notebook runs notebooks with papermill")
    ... except ImportError as exc:
    ...     print(exc)
    run_notebook runs notebooks with papermill, which needs the paper extra: pip install
    'resetlab[paper]'
    """
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        instead = f"; or {otherwise}" if otherwise else ""
        raise MissingExtraError(f"{what}, which needs the {extra} extra: pip install "
                                f"'resetlab[{extra}]'{instead}", name=exc.name or module
                                ) from exc
