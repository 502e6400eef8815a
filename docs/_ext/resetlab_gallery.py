"""The gallery's sources: the executed notebooks of the last ``make all``, and its report.

``docs/conf.py`` calls :func:`stage` before Sphinx reads anything. It copies
``$RESETLAB_DOCS_NOTEBOOKS/<stem>.ipynb`` (default ``<root>/build/notebooks``) for every
notebook of ``<root>/notebooks/`` into ``docs/gallery/_notebooks/``, which myst-nb renders
with execution off (the notebooks are shown as they ran, never run again), and the report
``$RESETLAB_DOCS_REPORT`` (default: ``report/`` beside the notebooks' folder, i.e.
``build/report``) into ``docs/_extra/report/``, which ``html_extra_path`` copies to the site's
``report/``. Both folders are build products (git-ignored, ``docs/.gitignore``). A file is
copied only when it differs (its time kept), so an incremental build rereads only the
notebooks that changed.

When a notebook or the report is missing, :func:`stage` raises :class:`MissingBuild` with a
one-line message (``run make all first``).
"""

from __future__ import annotations

import filecmp
import os
import shutil
from pathlib import Path

NOTEBOOKS_ENV = "RESETLAB_DOCS_NOTEBOOKS"
REPORT_ENV = "RESETLAB_DOCS_REPORT"
GALLERY = Path("gallery") / "_notebooks"
EXTRA = Path("_extra")

#: The gallery's order: the paper's notebooks in the order of the paper, then the three beyond
#: it (README "What is reproduced where"); a notebook not named here follows in name order.
ORDER = ("cglp_hosidf", "shaping_filter", "plant", "open_loop", "closed_loop", "sensitivity",
         "multiple_reset", "tracking", "virtual_experiment", "toolbox_example", "design",
         "scorecard")


class MissingBuild(RuntimeError):
    """The executed notebooks or the report the gallery shows are not there."""


def stems(root: Path) -> list[str]:
    """The checkout's notebooks, in the gallery's order."""
    found = sorted(p.stem for p in (root / "notebooks").glob("*.ipynb"))
    return [s for s in ORDER if s in found] + [s for s in found if s not in ORDER]


def _sync_file(src: Path, dst: Path) -> None:
    if not dst.is_file() or not filecmp.cmp(src, dst, shallow=False):
        shutil.copy2(src, dst)


def _sync_tree(src: Path, dst: Path) -> None:
    """Make ``dst`` a copy of ``src`` (files compared by content; stale files removed)."""
    dst.mkdir(parents=True, exist_ok=True)
    wanted = {p.name for p in src.iterdir()}
    for old in dst.iterdir():
        if old.name not in wanted:
            shutil.rmtree(old) if old.is_dir() and not old.is_symlink() else old.unlink()
    for item in src.iterdir():
        if item.is_dir():
            _sync_tree(item, dst / item.name)
        else:
            if (dst / item.name).is_dir():
                shutil.rmtree(dst / item.name)
            _sync_file(item, dst / item.name)


def stage(root: Path, srcdir: Path) -> tuple[Path, Path]:
    """Copy the executed notebooks and the report into the documentation's source folder.

    Returns the folders they were read from, ``(notebooks, report)``.
    """
    notebooks = Path(os.environ.get(NOTEBOOKS_ENV) or root / "build" / "notebooks").resolve()
    report = Path(os.environ.get(REPORT_ENV) or notebooks.parent / "report").resolve()
    wanted = stems(root)
    missing = [s for s in wanted if not (notebooks / f"{s}.ipynb").is_file()]
    if missing:
        what = "no folder" if not notebooks.is_dir() else f"no {', '.join(missing)}"
        raise MissingBuild(f"docs: error: the gallery needs the executed notebooks of make all "
                           f"in {notebooks} ({what}; {NOTEBOOKS_ENV} names another folder): "
                           f"run make all first")
    if not (report / "index.html").is_file():
        raise MissingBuild(f"docs: error: the gallery links the reproduction report, but "
                           f"{report / 'index.html'} is missing ({REPORT_ENV} names another "
                           f"folder): run make all first")
    gallery = srcdir / GALLERY
    gallery.mkdir(parents=True, exist_ok=True)
    for old in gallery.glob("*.ipynb"):
        if old.stem not in wanted:
            old.unlink()
    for stem in wanted:
        _sync_file(notebooks / f"{stem}.ipynb", gallery / f"{stem}.ipynb")
    _sync_tree(report, srcdir / EXTRA / "report")
    return notebooks, report
