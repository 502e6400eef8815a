"""A build with warnings is not passed by the next, incremental one (a Sphinx extension).

Sphinx reports a document's warnings when it reads the document, and an incremental build reads
only what changed: run again after a failed ``make docs``, it would pass with the same broken
references. So when a build ends with a warning (or an error) this records it, a file in the
doctrees folder; the next build then reads every document again, and fails again until the
warnings are gone. After a clean build, builds are incremental again.
"""

from __future__ import annotations

from pathlib import Path

MARKER = "resetlab-had-warnings"


def _marker(app) -> Path:
    return Path(app.doctreedir) / MARKER


def reread_all(app, env, added, changed, removed) -> list[str]:
    """Every document, when the last build had warnings (its warnings are to be seen again)."""
    if not _marker(app).exists():
        return []
    return sorted(set(env.found_docs) - set(added) - set(changed))


def record(app, exception) -> None:
    """Record whether this build had a warning (Sphinx's count; unknown counts as one)."""
    marker = _marker(app)
    if exception is None and getattr(app, "_warncount", 1) == 0:
        marker.unlink(missing_ok=True)
    else:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.touch()


def setup(app):
    """Connect the two handlers."""
    app.connect("env-get-outdated", reread_all)
    app.connect("build-finished", record)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
