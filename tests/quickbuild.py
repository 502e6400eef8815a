"""One quick run of each notebook per test session, shared by every test that reads it.

The notebook, report, comparison and figure tests all read the outputs of quick runs
(``quick=True``); each notebook runs once into one folder, as ``make all`` runs them into
``build/``, and every test (on every pytest-xdist worker) that needs it reads that folder.
A file lock per notebook makes the workers agree on who runs it: the first to ask runs it
(its Makefile prerequisites first), the others wait for it. A failed run is recorded with
its message, so that every test that needs it fails with that message instead of running it
again. ``prebuild`` lets an idle worker run the notebooks nobody has started yet, longest
first, so that both cores stay busy while the quick build is made. The report of the quick
runs is made once the same way (``report``), for the report's and the documentation's tests.

Written by hand: pytest-xdist shares no fixture between workers, and its documentation's
recipe for a session-wide artefact is this one (a file lock in the session's common base
folder, ``getbasetemp().parent``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

from filelock import FileLock, Timeout

from resetlab.paper.runner import NotebookFailed, run_notebook

#: The longer quick runs, longest first (measured on the project's 2-core machine, 2026-12-24),
#: for prebuild; the others follow in name order. Only the order of the runs depends on it.
LONGEST_FIRST = ("open_loop", "scorecard", "plant", "tracking", "toolbox_example",
                 "virtual_experiment", "shaping_filter", "sensitivity")


class QuickRunFailed(RuntimeError):
    """A notebook's quick run failed (here or on another worker); the message is its error."""


class QuickBuild:
    """The quick runs of the notebooks in one folder, each made once per session.

    Parameters
    ----------
    folder : Path
        Where the notebooks write (``notebooks/``, ``results/``, ``figures/``), as ``build/``.
    prerequisites : mapping
        ``stem -> [stems it reads]``: the Makefile's notebook-on-notebook prerequisites.
    stems : sequence of str
        Every notebook of the checkout.
    """

    def __init__(self, folder: Path, prerequisites: Mapping[str, Sequence[str]],
                 stems: Sequence[str]) -> None:
        self.folder = Path(folder)
        self.state = self.folder.parent / f"{self.folder.name}-state"
        self.state.mkdir(parents=True, exist_ok=True)
        self.prerequisites = {k: list(v) for k, v in prerequisites.items()}
        self.stems = list(stems)

    def __call__(self, *stems: str) -> Path:
        """The folder, once every notebook of ``stems`` (and what it reads) ran in it."""
        for stem in stems:
            self._ensure(stem)
        return self.folder

    def report(self) -> Path:
        """The reproduction report of the quick runs, built once per session (by the report
        command's function, from every notebook's run, as ``make all`` builds
        ``build/report/``) into ``<folder>-report/``, beside the folder it reads. Tests read
        it; one that writes (a screenshot, a broken copy) works on a copy."""
        from resetlab.paper import report as rp

        self(*self.stems)
        out = self.folder.parent / f"{self.folder.name}-report"

        def build() -> None:
            if rp.main(["--build", str(self.folder), "--out", str(out)]) != 0:
                raise QuickRunFailed(f"the report of {self.folder} failed (its messages are "
                                     "in the output of the test that built it)")

        self._once("report", build)
        return out

    def prebuild(self) -> None:
        """Run, longest first, each notebook that no worker has started yet and whose
        prerequisites are done; again until there is none."""
        order = [s for s in LONGEST_FIRST if s in self.stems]
        order += sorted(s for s in self.stems if s not in order)
        ran = True
        while ran:
            ran = False
            for stem in order:
                ready = all(self._done(p) for p in self.prerequisites.get(stem, ()))
                if ready and not self._started(stem):
                    try:
                        ran |= self._ensure(stem, wait=False)
                    except QuickRunFailed:
                        pass  # the tests that need it report it

    def _done(self, stem: str) -> bool:
        return (self.state / f"{stem}.done").exists()

    def _started(self, stem: str) -> bool:
        return (self.state / f"{stem}.started").exists()

    def _ensure(self, stem: str, wait: bool = True) -> bool:
        """Make sure ``stem`` ran (True if this call ran it); ``wait=False``: return at once
        if another worker holds it."""
        for pre in self.prerequisites.get(stem, ()):
            self._ensure(pre)
        return self._once(stem, lambda: run_notebook(stem, {"quick": True}, self.folder),
                          wait=wait)

    def _once(self, name: str, make, wait: bool = True) -> bool:
        """Run ``make()`` under ``name``'s lock unless it is done (True if this call ran it);
        a failure is recorded and raised again as QuickRunFailed for every later call;
        ``wait=False``: return at once if another worker holds the lock."""
        lock = FileLock(str(self.state / f"{name}.lock"))
        try:
            lock.acquire(timeout=-1 if wait else 0)
        except Timeout:
            return False  # another worker is running it
        try:
            done, failed = (self.state / f"{name}.{x}" for x in ("done", "failed"))
            if failed.exists():
                raise QuickRunFailed(failed.read_text())
            if done.exists():
                return False
            (self.state / f"{name}.started").touch()
            try:
                make()
            except (NotebookFailed, QuickRunFailed) as exc:
                failed.write_text(f"quick run of {name!r} failed: {exc}")
                raise QuickRunFailed(failed.read_text()) from None
            done.touch()
            return True
        finally:
            lock.release()
