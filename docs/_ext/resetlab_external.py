"""References to other projects' names as links to their documentation, made offline.

The build fetches nothing (no intersphinx inventory): a docstring's ``:func:`scipy.optimize.
least_squares``` or a class's base ``argparse.ArgumentParser`` becomes a link to the page that
project's documentation gives that name, by the project's own URL scheme (Python's library
reference, numpy's, scipy's, matplotlib's, python-control's and jsonschema's pages). Only names
that exist resolve: the name is imported first, so a misspelt one stays a warning (an error
in the strict build). A name of this project is never resolved here.
"""

from __future__ import annotations

import builtins
import importlib
import sys

from docutils import nodes

#: project -> the URL of a name's page (``{name}``: the dotted name; ``{module}``: its module).
SCHEMES = {
    "python": "https://docs.python.org/3/library/{module}.html#{name}",
    "numpy": "https://numpy.org/doc/stable/reference/generated/{name}.html",
    "scipy": "https://docs.scipy.org/doc/scipy/reference/generated/{name}.html",
    "matplotlib": "https://matplotlib.org/stable/api/_as_gen/{name}.html",
    "control": "https://python-control.readthedocs.io/en/stable/generated/{name}.html",
    "jsonschema": "https://python-jsonschema.readthedocs.io/en/stable/api/{path}/#{name}",
}
BUILTIN_PAGE = "https://docs.python.org/3/library/functions.html#{name}"
MODULE_PAGE = "https://docs.python.org/3/library/{module}.html"


def _split(name: str) -> tuple[str, object] | None:
    """``(module, object)`` of a dotted name that exists, the longest importable prefix being
    the module."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return None
            obj = getattr(obj, attr)
        return ".".join(parts[:i]), obj
    return None


def url(name: str, reftype: str) -> str | None:
    """The documentation URL of another project's dotted ``name``, or None."""
    top = name.partition(".")[0]
    if "." not in name and callable(getattr(builtins, name, None)):
        return BUILTIN_PAGE.format(name=name)  # open, len, ...
    project = "python" if top in sys.stdlib_module_names else top
    if project not in SCHEMES or top == "resetlab":
        return None
    try:
        found = _split(name)
    except Exception:  # importing another project's module failed: not resolved here
        return None
    if found is None:
        return None
    module, _ = found
    if project == "python":
        if reftype == "mod" or module == name:
            return MODULE_PAGE.format(module=module)
        return SCHEMES["python"].format(module=module, name=name)
    if name.startswith("numpy.typing."):
        return f"https://numpy.org/doc/stable/reference/typing.html#{name}"
    return SCHEMES[project].format(module=module, name=name, path=module.replace(".", "/"))


def missing_reference(app, env, node, contnode):
    """Link a Python reference to another project's name to that project's page."""
    if node.get("refdomain") != "py":
        return None
    target = node["reftarget"].lstrip(".~")
    link = url(target, node.get("reftype", ""))
    if link is None:
        return None
    ref = nodes.reference("", "", internal=False, refuri=link, reftitle=target)
    ref += contnode
    return ref


def setup(app):
    """Register the resolver, after the library's own (``resetlab_api``)."""
    app.connect("missing-reference", missing_reference, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
