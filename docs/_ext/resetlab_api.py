"""The API reference's pages, generated from the packages themselves (a Sphinx extension).

Every public module of :mod:`resetlab` and :mod:`resetlab.paper` (a module no part of whose
dotted name starts with ``_``) gets a page, ``api/_generated/<module>.rst``: its docstring,
then its names. A name is public if it is in the module's ``__all__`` (or, for a module
without one, defined there without a leading ``_``). Each class, exception and function gets
a page of its own, ``api/_generated/<module>.<name>.rst``, on the page of the module that
defines it; a constant is described on that module's page. A module that re-exports names
(``resetlab`` itself, ``resetlab.paper``, ``resetlab.sim``) lists them with links to where they
are defined, grouped by that module. The underscore modules, the helpers the modules share,
get a page each under "Internals" (their names on it), as the public docstrings point to them.

The pages are written at configuration time, before Sphinx reads its sources, and a page is
rewritten only when its text changes (so that an incremental build rereads only what changed).
``tests/test_docs.py`` walks the packages on its own and checks the built site's
``objects.inv`` against that walk.

A reference to a name where it is re-exported or imported (``resetlab.ResetLoop``, or
``paper_case`` in the docstring of :mod:`resetlab.paper`), or to a method a class inherits,
resolves to the page where it is described (the ``missing-reference`` handler): what a user
imports is what the documentation links. A name the library does not have stays unresolved.
"""

from __future__ import annotations

import ast
import functools
import importlib
import importlib.util
import inspect
import pkgutil
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from sphinx.ext import autosummary
from sphinx.util.nodes import make_refnode

PACKAGE = "resetlab"
#: Where the generated pages go, relative to the documentation's source folder.
OUT = Path("api") / "_generated"
#: A constant whose value is written out at most this long (longer: its name and comment only).
VALUE_WIDTH = 72


@dataclass(frozen=True)
class Name:
    """A public name of a module: where it is defined, and what it is."""

    module: str  # the module whose __all__ holds it
    name: str
    canonical: str  # the dotted name of its definition
    kind: str  # "class", "exception", "function" or "data"

    @property
    def defined_here(self) -> bool:
        """True if the module's page describes it (it is defined in this module)."""
        return self.canonical == f"{self.module}.{self.name}"


def is_private(modname: str) -> bool:
    """True if a part of the dotted name starts with an underscore."""
    return any(part.startswith("_") for part in modname.split("."))


@functools.cache
def _all_modules() -> tuple[str, ...]:
    package = importlib.import_module(PACKAGE)
    return (PACKAGE, *(m.name for m in pkgutil.walk_packages(package.__path__, f"{PACKAGE}.")))


def modules(private: bool = False) -> list[str]:
    """The dotted names of the package's modules, the package first (public ones only unless
    ``private``)."""
    return [m for m in _all_modules() if is_private(m) == private]


def _kind(obj: object) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if callable(obj):
        return "function"
    return "data"


@functools.cache
def _top_level_names(modname: str) -> frozenset[str]:
    """The names the source of ``modname`` assigns at its top level."""
    spec = importlib.util.find_spec(modname)
    tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
    found = set()
    for node in tree.body:
        targets = (node.targets if isinstance(node, ast.Assign)
                   else [node.target] if isinstance(node, ast.AnnAssign) else [])
        for target in targets:
            found.update(leaf.id for leaf in ast.walk(target) if isinstance(leaf, ast.Name))
    return frozenset(found)


def _assigned(modname: str, name: str) -> bool:
    """True if the source of ``modname`` assigns ``name`` at its top level."""
    return name in _top_level_names(modname)


def _data_origin(modname: str, name: str) -> str:
    """The module that assigns the constant ``modname.name``: this one, else the module of
    the library that assigns a name ``name`` to the same object (an import, or a lazy
    package's attribute)."""
    if _assigned(modname, name):
        return modname
    value = getattr(importlib.import_module(modname), name)
    for other in modules() + modules(private=True):
        module = importlib.import_module(other)
        if getattr(module, name, None) is value and other != modname and _assigned(other, name):
            return other
    return modname


def _canonical(modname: str, name: str, obj: object) -> str:
    """The dotted name of the definition of ``modname.name`` (a public module's: a name defined
    in an underscore module is described where it is made public)."""
    kind = _kind(obj)
    if kind == "data":
        home, qualname = _data_origin(modname, name), name
    else:
        home = getattr(obj, "__module__", None) or modname
        qualname = getattr(getattr(obj, "py_func", obj), "__qualname__", name)
    if home == modname or (is_private(home) and not is_private(modname)):
        return f"{modname}.{name}"
    return f"{home}.{qualname}"


def _listed(module) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is not None:
        return list(names)
    return [n for n, v in vars(module).items()
            if not n.startswith("_") and getattr(v, "__module__", None) == module.__name__]


def public_names(modname: str) -> list[Name]:
    """The public names of a module, submodules left out, in ``__all__``'s order."""
    module = importlib.import_module(modname)
    out = []
    for name in _listed(module):
        obj = getattr(module, name)
        if not inspect.ismodule(obj):
            out.append(Name(modname, name, _canonical(modname, name, obj), _kind(obj)))
    return out


# -- the pages ----------------------------------------------------------------------------------

def _title(text: str, char: str = "=") -> list[str]:
    text = text.replace("_", r"\_")
    return [text, char * len(text), ""]


_ROLE = re.compile(r":[\w:]+:`(?:([^`<]*?)\s*<[^`>]*>|~?(?:[\w.]*\.)?([^`]*?))`")


def summary(obj: object) -> str:
    """The first line of a docstring, its cross-references written as literals (a module's
    summary in a table on another module's page, where its relative names do not resolve)."""
    doc = inspect.getdoc(obj) or ""
    first = doc.strip().split("\n\n", 1)[0].replace("\n", " ")
    return _ROLE.sub(lambda m: f"``{(m.group(1) or m.group(2)).strip()}``", first)


def _summary_table(entries: list[str], current: str) -> list[str]:
    return [f".. currentmodule:: {current}", "", ".. autosummary::", "   :nosignatures:", "",
            *(f"   {e}" for e in entries), ""]


def _module_table(names: list[str]) -> list[str]:
    lines = [".. list-table::", "   :widths: 30 70", "   :class: autosummary", ""]
    for name in names:
        lines += [f"   * - :py:mod:`{name}`", f"     - {summary(importlib.import_module(name))}"]
    return [*lines, ""]


def _submodules(modname: str, private: bool = False) -> list[str]:
    prefix = f"{modname}."
    return [m for m in modules(private) if m.startswith(prefix) and "." not in m[len(prefix):]]


def _constant_lines(name: Name) -> list[str]:
    value = getattr(importlib.import_module(name.module), name.name)
    lines = [f".. autodata:: {name.name}"]
    if len(repr(value)) > VALUE_WIDTH:
        lines.append("   :no-value:")
    return [*lines, ""]


GROUPS = (("class", "Classes"), ("exception", "Exceptions"), ("function", "Functions"))
INLINE = {"class": "autoclass", "exception": "autoexception", "function": "autofunction"}


def private_ancestry(cls: type) -> bool:
    """True if the class inherits from an underscore class of the library, whose public
    methods are then described on the class's page."""
    return any(b.__name__.startswith("_") and b.__module__.startswith(PACKAGE)
               for b in cls.__mro__[1:])


def show_inherited() -> dict[str, bool]:
    """numpydoc's ``show_inherited_class_members``: the inherited methods are listed for the
    classes with an underscore ancestor only."""
    out = {}
    for modname in modules() + modules(private=True):
        module = importlib.import_module(modname)
        for n in public_names(modname):
            obj = getattr(module, n.name)
            if n.defined_here and inspect.isclass(obj):
                out[n.canonical] = private_ancestry(obj)
    return out


def _members(name: Name) -> list[str]:
    lines = [f".. {INLINE[name.kind]}:: {name.name}"]
    if name.kind in ("class", "exception"):
        cls = getattr(importlib.import_module(name.module), name.name)
        lines += ["   :members:"]
        if _public_bases(cls) != [object]:
            lines += ["   :show-inheritance:"]  # not for a plain class: "Bases: object"
        if private_ancestry(cls):
            lines += ["   :inherited-members:"]
        if "__call__" in vars(cls):
            lines += ["   :special-members: __call__"]
    return [*lines, ""]


def _elsewhere(modname: str, names: list[Name]) -> list[str]:
    groups: dict[str, list[Name]] = {}
    for n in names:
        if not n.defined_here:
            groups.setdefault(n.canonical.rpartition(".")[0], []).append(n)
    if not groups:
        return []
    if importlib.util.find_spec(modname).submodule_search_locations:  # a package
        lines = [*_title("Names", "-"),
                 f"``import {modname}`` gives these names (``{modname}.{names[0].name}``, ...), "
                 "each described in the module that defines it.", ""]
    else:
        lines = [*_title("Names defined elsewhere", "-"),
                 f"``{modname}`` makes these names available too; each is described in the "
                 "module that defines it.", ""]
    for home, group in groups.items():
        lines += _title(f"From {home}", "~")
        callables = [n.canonical.rpartition(".")[2] for n in group if n.kind != "data"]
        if callables:
            lines += _summary_table(callables, home)
        data = [n for n in group if n.kind == "data"]
        if data:
            lines += [f"Constants: {', '.join(f':py:data:`~{n.canonical}`' for n in data)}.", ""]
    return lines


def module_page(modname: str, inline: bool = False) -> str:
    """The reST of a module's page: its docstring and its names, each class, exception and
    function on a page of its own (``inline``: on this page), constants on this page."""
    names = public_names(modname)
    lines = [*_title(modname), f".. automodule:: {modname}", ""]
    subs = _submodules(modname)
    if subs:
        lines += [*_title("Modules", "-"), *_module_table(subs),
                  ".. toctree::", "   :hidden:", "", *(f"   {s}" for s in subs), ""]
    own = [n for n in names if n.defined_here]
    for kind, heading in GROUPS:
        group = [n for n in own if n.kind == kind]
        if not group:
            continue
        lines += [*_title(heading, "-"), *_summary_table([g.name for g in group], modname)]
        if inline:
            for g in group:
                lines += _members(g)
        else:
            lines += [".. toctree::", "   :hidden:", "", *(f"   {g.canonical}" for g in group), ""]
    constants = [n for n in own if n.kind == "data"]
    if constants:
        lines += [*_title("Constants", "-"), f".. currentmodule:: {modname}", ""]
        for n in constants:
            lines += _constant_lines(n)
    lines += _elsewhere(modname, names)
    return "\n".join(lines) + "\n"


def object_page(name: Name) -> str:
    """The reST of a class's, an exception's or a function's page."""
    return "\n".join([*_title(name.name), f".. currentmodule:: {name.module}", "",
                      *_members(name)]) + "\n"


INTERNALS = "resetlab.internals"


def internals_page() -> str:
    """The reST of the page listing the underscore modules."""
    subs = modules(private=True)
    return "\n".join([
        *_title("Internals"),
        "The underscore modules hold what several modules share (a helper shared between "
        "modules is a public name of an underscore module, and no underscore name is imported "
        "from another module). They are not part of the API: they may change without notice; "
        "they are described here because the public docstrings point to them.", "",
        *_module_table(subs), ".. toctree::", "   :hidden:", "", *(f"   {s}" for s in subs),
        ""]) + "\n"


def pages() -> Iterator[tuple[str, str]]:
    """``(file name, reST)`` of every generated page."""
    for modname in modules():
        yield f"{modname}.rst", module_page(modname)
        for name in public_names(modname):
            if name.defined_here and name.kind != "data":
                yield f"{name.canonical}.rst", object_page(name)
    yield f"{INTERNALS}.rst", internals_page()
    for modname in modules(private=True):
        yield f"{modname}.rst", module_page(modname, inline=True)


def write_pages(srcdir: Path) -> list[str]:
    """Write the generated pages into ``srcdir/api/_generated`` (only those whose text changed;
    stale ones removed) and return their file names."""
    out = srcdir / OUT
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for filename, text in pages():
        path = out / filename
        if not path.is_file() or path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
        written.append(filename)
    for stale in {p.name for p in out.glob("*.rst")} - set(written):
        (out / stale).unlink()
    return written


# -- references ---------------------------------------------------------------------------------

def _lookup(path: str) -> tuple[object, object] | None:
    """``(parent, object)`` that the dotted ``path`` names in the library, or None."""
    parts = path.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        parent = None
        for attr in parts[i:]:
            parent, obj = obj, getattr(obj, attr, _MISSING)
            if obj is _MISSING:
                return None
        return parent, obj
    return None


_MISSING = object()


def definitions(path: str) -> list[str]:
    """The dotted names under which the object that ``path`` names may be described, best
    first: where it is defined (``resetlab.ResetLoop`` -> ``resetlab.loop.ResetLoop``; an
    inherited method's class; a property's getter), and for an attribute of a class, that
    attribute of the class where the class is defined (an inherited method described on the
    subclass's page). Empty when ``path`` names nothing of the library."""
    if not path.startswith(f"{PACKAGE}."):
        return []
    found = _lookup(path)
    if found is None:
        return []
    parent, obj = found
    if inspect.ismodule(obj):
        return [obj.__name__]
    name = path.rpartition(".")[2]
    out = []
    func = getattr(obj, "fget", None) or getattr(obj, "py_func", None) or obj
    if (inspect.isclass(func) or inspect.isroutine(func)) and hasattr(func, "__qualname__"):
        out.append(f"{func.__module__}.{func.__qualname__}")
    elif inspect.ismodule(parent):
        out.append(f"{_data_origin(parent.__name__, name)}.{name}")
    if inspect.isclass(parent):
        owner = next((c for c in parent.__mro__ if name in vars(c)), parent)
        out += [f"{owner.__module__}.{owner.__qualname__}.{name}",
                f"{parent.__module__}.{parent.__qualname__}.{name}"]
    return list(dict.fromkeys(out))


def _candidates(node) -> Iterator[str]:
    target = node["reftarget"].lstrip(".~")
    modname, classname = node.get("py:module"), node.get("py:class")
    if modname and classname:
        yield f"{modname}.{classname}.{target}"
    if modname:
        yield f"{modname}.{target}"
    yield target


def missing_reference(app, env, node, contnode):
    """Resolve a Python reference that names an object of the library by another path than
    its definition's (re-exported, imported into the module, inherited) to its description."""
    if node.get("refdomain") != "py":
        return None
    objects = env.get_domain("py").objects
    for candidate in _candidates(node):
        try:
            names = definitions(candidate)
        except Exception:  # a name whose import fails is simply not resolved here
            names = []
        for canonical in names:
            entry = objects.get(canonical)
            if entry is not None:
                return make_refnode(app.builder, node.get("refdoc", ""), entry.docname,
                                    entry.node_id, contnode, canonical)
    return None


def _public_bases(cls: type, bases=None) -> list:
    """The bases of ``cls``, an underscore base class of the library replaced by its own."""
    def expand(base):
        if (inspect.isclass(base) and base.__name__.startswith("_")
                and base.__module__.startswith(PACKAGE)):
            return [b for up in base.__bases__ for b in expand(up)]
        return [base]
    found = [b for base in (cls.__bases__ if bases is None else bases) for b in expand(base)]
    return list(dict.fromkeys(found)) or [object]


def public_bases(app, name, obj, options, bases) -> None:
    """Show a class's public ancestors in place of an underscore base class."""
    if inspect.isclass(obj):
        bases[:] = _public_bases(obj, list(bases))


# -- autosummary's summaries ---------------------------------------------------------------------

_LITERAL = re.compile(r"``.+?``")
_sphinx_extract_summary = autosummary.extract_summary


def extract_summary(doc, settings) -> str:
    """autosummary's summary of a docstring, not cut inside an inline literal.

    autosummary ends the first sentence at the first period followed by a space, also
    inside ````C_t = N_1 .. N_n````, and the cut literal is then a reST error in the table.
    Here the sentence ends at the first such period outside inline literals.
    """
    summary = _sphinx_extract_summary(doc, settings)
    if summary.count("``") % 2 == 0:
        return summary
    lines: list[str] = []
    for line in doc:  # the first stanza, as autosummary takes it
        if line.strip():
            lines.append(line.strip())
        elif lines:
            break
    stanza = " ".join(lines)
    masked = _LITERAL.sub(lambda m: "x" * len(m.group()), stanza)
    end = re.search(r"\.(\s|$)", masked)
    return stanza[:end.start() + 1] if end else stanza


def setup(app):
    """Register the reference resolver, the bases filter and the summaries (the pages are
    written by ``docs/conf.py``)."""
    autosummary.extract_summary = extract_summary
    app.connect("missing-reference", missing_reference)
    app.connect("autodoc-process-bases", public_bases)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
