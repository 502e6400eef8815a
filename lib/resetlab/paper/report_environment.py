"""Where and with what the reproduction report was built: the facts of its volatile header
(the date, the git commit and whether the checkout has changes, the package versions and the
machine), probed by :func:`collect_environment`.
"""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path
from typing import Any

from .results import find_root

__all__ = ["PACKAGES", "collect_environment"]

#: Packages whose versions the header gives (python comes first, from the interpreter).
PACKAGES = ("numpy", "scipy", "control", "numba", "matplotlib", "papermill", "nbconvert",
            "latex2mathml", "resetlab")


def _git(root: Path, *args: str) -> str | None:
    """``git <args>``'s output in ``root``, or None if git fails or is missing."""
    try:
        out = subprocess.run(["git", *args], cwd=root, capture_output=True, text=True,
                             timeout=30, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout


def _cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``), else what :mod:`platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def collect_environment(root: Path | str | None = None) -> dict[str, Any]:
    """Date, git commit and state, package versions and the machine (the report's header).

    Parameters
    ----------
    root : pathlib.Path or str, optional
        The checkout whose git commit is read (default: :func:`find_root`'s).

    Returns
    -------
    dict
        ``date`` (UTC), ``commit`` (None outside git), ``dirty`` and ``changed`` (the
        number of changed files), ``versions`` (``(name, version)`` pairs, Python first) and
        ``machine`` (platform, CPU, CPU count, interpreter).

    Raises
    ------
    FileNotFoundError
        If ``root`` is None and no checkout is found.
    """
    root = Path(root) if root is not None else find_root()
    head = _git(root, "rev-parse", "HEAD")
    status = _git(root, "status", "--porcelain") if head else None
    changed = [line for line in (status or "").splitlines() if line.strip()]
    versions = [("python", platform.python_version())]
    for name in PACKAGES:
        try:
            versions.append((name, metadata.version(name)))
        except metadata.PackageNotFoundError:
            versions.append((name, "not installed"))
    return {
        "date": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "commit": head.strip() if head else None,
        "dirty": bool(changed),
        "changed": len(changed),
        "versions": versions,
        "machine": {"platform": platform.platform(), "cpu": _cpu_model(),
                    "cpu_count": os.cpu_count() or 0,
                    "python": sys.executable},
    }
